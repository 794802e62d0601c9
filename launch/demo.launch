<launch>
  <!-- The simulated demo (docs/SIMULATOR.md): map server + simulator + localizer, optionally rviz and a bag.
       Live:      roslaunch dkff_localization demo.launch rviz:=true
       Headless:  rosrun dkff_localization run_demo   (what `make demo` runs; records and evaluates) -->
  <arg name="map" default="$(find dkff_localization)/maps/demo_town.osm"
       doc="Lanelet2 map to drive on and localize against"/>
  <arg name="origin_latitude" default="49.02" doc="[deg] map origin (the demo town's; 49.0 for the real map)"/>
  <arg name="origin_longitude" default="8.43" doc="[deg] map origin (the demo town's; 8.4 for the real map)"/>
  <arg name="origin_altitude" default="0.0" doc="[m] map origin altitude"/>
  <arg name="projection" default="utm" doc="utm | local_cartesian"/>
  <arg name="simulator_config" default="" doc="YAML merged over config/simulator.yaml (noise, sensors, route)"/>
  <arg name="localizer_config" default="$(find dkff_localization)/config/full_sensor_suite.yaml"/>
  <arg name="duration" default="60" doc="[s] simulated drive; the launch ends when the simulator is done"/>
  <arg name="seed" default="1" doc="random seed of the simulator's noise"/>
  <arg name="rate_factor" default="1.0" doc="simulated seconds per wall second"/>
  <arg name="rviz" default="false" doc="start rviz with rviz/localization.rviz"/>
  <arg name="viz" default="$(arg rviz)" doc="start the viz_helper (GPS fixes, detections, trails for rviz)"/>
  <arg name="record" default="false" doc="record estimate, truth, GPS, map and local filters into output_dir"/>
  <arg name="output_dir" default="$(env HOME)/.ros/dkff_demo" doc="folder of demo.bag when record:=true"/>
  <arg name="sim_required" default="true" doc="shut the whole launch down when the simulator finishes"/>

  <param name="/use_sim_time" value="true"/>

  <include file="$(find dkff_localization)/launch/map_server.launch">
    <arg name="map_file" value="$(arg map)"/>
    <arg name="projection" value="$(arg projection)"/>
    <arg name="origin_latitude" value="$(arg origin_latitude)"/>
    <arg name="origin_longitude" value="$(arg origin_longitude)"/>
    <arg name="origin_altitude" value="$(arg origin_altitude)"/>
  </include>

  <!-- The simulator reads config/simulator.yaml itself; simulator_config is merged over it, then these. -->
  <node pkg="dkff_localization" type="simulator" name="simulator" output="screen"
        required="$(arg sim_required)">
    <param name="config_file" value="$(arg simulator_config)"/>
    <param name="map/file" value="$(arg map)"/>
    <param name="map/projection" value="$(arg projection)"/>
    <param name="map/origin/latitude" value="$(arg origin_latitude)"/>
    <param name="map/origin/longitude" value="$(arg origin_longitude)"/>
    <param name="map/origin/altitude" value="$(arg origin_altitude)"/>
    <!-- The demo town's heights come from this profile; any other map uses its own heights. -->
    <param name="map/base_elevation_file"
           value="$(eval 'maps/demo_town_elevation.yaml' if arg('map').endswith('maps/demo_town.osm') else '')"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="rate_factor" value="$(arg rate_factor)"/>
  </node>

  <include file="$(find dkff_localization)/launch/localization.launch">
    <arg name="config" value="$(arg localizer_config)"/>
    <arg name="map_server" value="false"/>
    <arg name="rviz" value="false"/>
    <arg name="use_sim_time" value="true"/>
  </include>

  <node if="$(arg viz)" pkg="dkff_localization" type="viz_helper" name="viz_helper"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find dkff_localization)/rviz/localization.rviz"/>

  <node if="$(arg record)" pkg="rosbag" type="record" name="demo_recorder"
        args="-O $(arg output_dir)/demo.bag odometry/filtered ground_truth/odom gps/fix map
              dkff_localization/local_filters /tf /tf_static"/>
</launch>
