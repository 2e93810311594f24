<!-- The controllers (pluginlib's multi-library form, like sim_nodelets.xml). -->
<class_libraries>
  <library path="lib/libneurodyn_servo_nodelets">
    <class name="neurodyn/GazeController" type="neurodyn::GazeController" base_class_type="nodelet::Nodelet">
      <description>Image-based visual servoing of the pan-tilt head (ViSP vpServo, one vpFeaturePoint):
        keeps the recognised object at the image centre; zero whenever it is not RECOGNIZED or stale.</description>
    </class>
    <class name="neurodyn/GraspApproach" type="neurodyn::GraspApproach" base_class_type="nodelet::Nodelet">
      <description>A pre-grasp pose above the recognised object (~grasp_target); in simulation drives the
        arm there by position-based servoing (ViSP, KDL Jacobian); ~state idle/approaching/reached/aborted.</description>
    </class>
  </library>
</class_libraries>
