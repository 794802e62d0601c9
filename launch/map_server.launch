<launch>
  <!-- HD map server (docs/DETECTOR.md). Empty arguments are unset: a YAML map then uses the projection and
       origin written in it, a Lanelet2 map the utm projection (its origin must be given). -->
  <arg name="map_file" doc="path to a Lanelet2 .osm or a .yaml map (required)"/>
  <arg name="projection" default="" doc="utm | local_cartesian; empty = the YAML map's own, utm for .osm"/>
  <arg name="origin_latitude" default="" doc="[deg] map origin; required for .osm, overrides a YAML map's"/>
  <arg name="origin_longitude" default="" doc="[deg] map origin"/>
  <arg name="origin_altitude" default="" doc="[m] map origin altitude; empty = 0 when the origin is given"/>
  <arg name="types" default="[]" doc="element types to serve, e.g. [line_thin, stop_line]; [] = all but virtual"/>
  <arg name="frame_id" default="map" doc="frame of the served map"/>
  <arg name="node_name" default="map_server"/>

  <node pkg="dkff_localization" type="map_server" name="$(arg node_name)" output="screen" required="true">
    <param name="map_file" value="$(arg map_file)"/>
    <param name="projection" value="$(arg projection)" if="$(eval arg('projection') != '')"/>
    <param name="origin_latitude" value="$(arg origin_latitude)" if="$(eval arg('origin_latitude') != '')"/>
    <param name="origin_longitude" value="$(arg origin_longitude)" if="$(eval arg('origin_longitude') != '')"/>
    <param name="origin_altitude" value="$(arg origin_altitude)" if="$(eval arg('origin_altitude') != '')"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <rosparam param="types" subst_value="true">$(arg types)</rosparam>
  </node>
</launch>
