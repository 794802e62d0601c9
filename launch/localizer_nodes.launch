<launch>
  <!-- The nodes of localization.launch (which documents the arguments); included by it with all its arguments,
       inside the ns group when ns is set. Use localization.launch, not this file. -->
  <arg name="config"/>
  <arg name="use_nodelet"/>
  <arg name="manager"/>
  <arg name="start_manager"/>
  <arg name="map_server"/>
  <arg name="map_file"/>
  <arg name="map_projection"/>
  <arg name="map_origin_latitude"/>
  <arg name="map_origin_longitude"/>
  <arg name="rviz"/>
  <arg name="use_sim_time"/>
  <arg name="node_name"/>
  <arg name="ns"/>
  <arg name="required"/>
  <arg name="respawn"/>
  <arg name="respawn_delay"/>

  <group unless="$(arg use_nodelet)">
    <node pkg="dkff_localization" type="dkff_localization_node" name="$(arg node_name)" output="screen"
          required="$(arg required)" respawn="$(arg respawn)" respawn_delay="$(arg respawn_delay)">
      <rosparam command="load" file="$(find dkff_localization)/config/default.yaml"/>
      <rosparam command="load" file="$(arg config)"/>
    </node>
  </group>

  <group if="$(arg use_nodelet)">
    <node if="$(arg start_manager)" pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager"
          output="screen" required="$(arg required)" respawn="$(arg respawn)" respawn_delay="$(arg respawn_delay)"/>
    <node pkg="nodelet" type="nodelet" name="$(arg node_name)"
          args="load dkff_localization/LocalizationNodelet $(arg manager)" output="screen"
          required="$(arg required)" respawn="$(arg respawn)" respawn_delay="$(arg respawn_delay)">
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
