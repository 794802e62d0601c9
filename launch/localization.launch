<launch>
  <!-- The DKFF localizer (docs/NODE.md). On a bag:   roslaunch dkff_localization localization.launch use_sim_time:=true
       then `rosbag play` the bag with its clock option. Live: the same without use_sim_time. Safe to include in
       a vehicle's launch: /use_sim_time is set only when use_sim_time is given, nothing is required unless
       required:=true, and ns:=NAME puts the nodes and their relative topics into a namespace. -->
  <arg name="config" default="$(find dkff_localization)/config/gps_odom_imu.yaml"
       doc="sensor-set YAML loaded over config/default.yaml (inputs, model, profile)"/>
  <arg name="use_nodelet" default="false" doc="true: load the nodelet into a manager; false: standalone node"/>
  <arg name="manager" default="dkff_localization_manager"
       doc="nodelet manager name; started here unless start_manager is false"/>
  <arg name="start_manager" default="true" doc="use_nodelet: start the manager (false: join an existing one)"/>
  <arg name="map_server" default="false" doc="start the HD map server (launch/map_server.launch)"/>
  <arg name="map_file" default="" doc="map_server: Lanelet2 .osm or YAML map"/>
  <arg name="map_projection" default="" doc="map_server: utm | local_cartesian (empty: the map's own / utm)"/>
  <arg name="map_origin_latitude" default="" doc="map_server: [deg] origin (required for .osm)"/>
  <arg name="map_origin_longitude" default="" doc="map_server: [deg] origin"/>
  <arg name="rviz" default="false" doc="start rviz with rviz/localization.rviz"/>
  <arg name="use_sim_time" default=""
       doc="true: use /clock (rosbag play --clock, the simulator); empty (default): /use_sim_time left as it is"/>
  <arg name="node_name" default="dkff_localization"/>
  <arg name="ns" default="" doc="namespace of every node here, topics included (empty: the including one)"/>
  <arg name="required" default="false" doc="true: an exit of the localizer (or its manager) ends the launch"/>
  <arg name="respawn" default="false" doc="true: restart the localizer (or its manager) when it exits"/>
  <arg name="respawn_delay" default="1.0" doc="[s] wait before a respawn"/>

  <param if="$(eval arg('use_sim_time') != '')" name="/use_sim_time" value="$(arg use_sim_time)"/>

  <!-- roslaunch refuses an empty ns attribute: the nodes are in localizer_nodes.launch, included either way. -->
  <include if="$(eval arg('ns') == '')" file="$(find dkff_localization)/launch/localizer_nodes.launch"
           pass_all_args="true"/>
  <group if="$(eval arg('ns') != '')" ns="$(arg ns)">
    <include file="$(find dkff_localization)/launch/localizer_nodes.launch" pass_all_args="true"/>
  </group>
</launch>
