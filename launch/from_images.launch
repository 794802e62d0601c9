<launch>
  <!-- The camera path from pixels (docs/DETECTOR.md): the simulated demo whose camera lane lines come from
       rendered images through the lane-marking detector nodelet instead of the simulator's ideal detections.
         roslaunch dkff_localization from_images.launch rviz:=true
         roslaunch dkff_localization from_images.launch distortion:="[-0.28, 0.09, 0.0008, -0.0005, 0.0]" -->
  <arg name="map" default="$(find dkff_localization)/maps/demo_town.osm"/>
  <arg name="origin_latitude" default="49.02"/>
  <arg name="origin_longitude" default="8.43"/>
  <arg name="duration" default="60" doc="[s] simulated drive"/>
  <arg name="seed" default="1"/>
  <arg name="rate_factor" default="0.5" doc="simulated seconds per wall second (rendering costs CPU)"/>
  <arg name="width" default="1280" doc="[px] rendered image size (K is scaled)"/>
  <arg name="height" default="720"/>
  <arg name="distortion" default="[]" doc="plumb_bob k1 k2 p1 p2 k3 of the rendered lens; [] = rectified"/>
  <arg name="localizer_config" default="$(find dkff_localization)/config/from_images.yaml"/>
  <arg name="rviz" default="false"/>
  <arg name="record" default="false"/>
  <arg name="output_dir" default="$(env HOME)/.ros/dkff_demo"/>
  <arg name="sim_required" default="true"/>

  <include file="$(find dkff_localization)/launch/demo.launch">
    <arg name="map" value="$(arg map)"/>
    <arg name="origin_latitude" value="$(arg origin_latitude)"/>
    <arg name="origin_longitude" value="$(arg origin_longitude)"/>
    <arg name="duration" value="$(arg duration)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rate_factor" value="$(arg rate_factor)"/>
    <arg name="localizer_config" value="$(arg localizer_config)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="output_dir" value="$(arg output_dir)"/>
    <arg name="sim_required" value="$(arg sim_required)"/>
  </include>

  <node pkg="dkff_localization" type="camera_renderer" name="camera_renderer" output="screen">
    <param name="width" value="$(arg width)"/>
    <param name="height" value="$(arg height)"/>
    <rosparam param="distortion" subst_value="true">$(arg distortion)</rosparam>
  </node>

  <node pkg="nodelet" type="nodelet" name="lane_marking_detector"
        args="standalone dkff_localization/LaneMarkingDetectorNodelet" output="screen">
    <remap from="image" to="camera/render/image_raw"/>
    <remap from="camera_info" to="camera/render/camera_info"/>
    <remap from="lines" to="camera/detected_lines"/>
    <remap from="debug_image" to="camera/detector_debug_image"/>
    <param name="rectified" value="$(eval arg('distortion').strip() in ('[]', ''))"/>
  </node>
</launch>
