<library path="lib/libdkff_localization_nodelet">
  <class name="dkff_localization/LocalizationNodelet" type="dkff_localization::LocalizationNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Decentralized Kalman filter with feedback: fuses the configured inputs into map-relative odometry.</description>
  </class>
</library>
<library path="lib/libdkff_localization_detector_nodelet">
  <class name="dkff_localization/LaneMarkingDetectorNodelet" type="dkff_localization::LaneMarkingDetectorNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Lane-marking detector: camera images to ImageLineArray (Hesse lines with covariance, map_id 0) and a debug image.</description>
  </class>
</library>
