<!-- The scenario simulator alone (config/simulator.yaml), publishing /clock; see docs/SIMULATOR.md.
     roslaunch dkff_localization simulator.launch duration:=30 rate_factor:=0
     Give a map server the same map_file and (if any) the same elevation dict. -->
<launch>
  <arg name="map_file" default="$(find dkff_localization)/maps/demo_town.osm"/>
  <arg name="base_elevation_file" default="$(find dkff_localization)/maps/demo_town_elevation.yaml"
       doc="profile the map's own heights were made with; empty for other maps"/>
  <arg name="projection" default="utm"/>
  <arg name="origin_latitude" default="49.02"/>
  <arg name="origin_longitude" default="8.43"/>
  <arg name="origin_altitude" default="0.0"/>
  <arg name="config_file" default="" doc="YAML merged over config/simulator.yaml"/>
  <arg name="duration" default="60.0" doc="[s] simulated drive"/>
  <arg name="rate_factor" default="5.0" doc="x real time; 0 = as fast as possible"/>
  <arg name="seed" default="1"/>
  <arg name="required" default="true" doc="end the launch when the drive is over"/>

  <param name="/use_sim_time" value="true"/>
  <node pkg="dkff_localization" type="simulator" name="simulator" output="screen" required="$(arg required)">
    <param name="config_file" value="$(arg config_file)"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="rate_factor" value="$(arg rate_factor)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="map/file" value="$(arg map_file)"/>
    <param name="map/base_elevation_file" value="$(arg base_elevation_file)"/>
    <param name="map/projection" value="$(arg projection)"/>
    <param name="map/origin/latitude" value="$(arg origin_latitude)"/>
    <param name="map/origin/longitude" value="$(arg origin_longitude)"/>
    <param name="map/origin/altitude" value="$(arg origin_altitude)"/>
  </node>
</launch>
