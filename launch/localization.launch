<launch>
  <!-- The DKFF localizer (docs/NODE.md). On a bag:   roslaunch dkff_localization localization.launch use_sim_time:=true
       then `rosbag play` the bag with its clock option. Live: the same without use_sim_time. -->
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
  <arg name="use_sim_time" default="false" doc="use /clock (rosbag play --clock, the simulator)"/>
  <arg name="node_name" default="dkff_localization"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>

  <group unless="$(arg use_nodelet)">
    <node pkg="dkff_localization" type="dkff_localization_node" name="$(arg node_name)" output="screen"
          required="true">
      <rosparam command="load" file="$(find dkff_localization)/config/default.yaml"/>
      <rosparam command="load" file="$(arg config)"/>
    </node>
  </group>

  <group if="$(arg use_nodelet)">
    <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
          output="screen" required="true"/>
    <node pkg="nodelet" type="nodelet" name="$(arg node_name)"
          args="load dkff_localization/LocalizationNodelet $(arg manager)" output="screen" required="true">
      <rosparam command="load" file="$(find dkff_localization)/config/default.yaml"/>
      <rosparam command="load" file="$(arg config)"/>
    </node>
  </group>

  <include if="$(arg map_server)" file="$(find dkff_localization)/launch/map_server.launch">
    <arg name="map_file" value="$(arg map_file)"/>
    <arg name="projection" value="$(arg map_projection)"/>
    <arg name="origin_latitude" value="$(arg map_origin_latitude)"/>
    <arg name="origin_longitude" value="$(arg map_origin_longitude)"/>
  </include>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find dkff_localization)/rviz/localization.rviz"/>
</launch>
