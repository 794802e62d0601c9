<library path="lib/libdkff_localization_nodelet">
  <class name="dkff_localization/LocalizationNodelet" type="dkff_localization::LocalizationNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Decentralized Kalman filter with feedback: fuses the configured inputs into map-relative odometry.</description>
  </class>
</library>
