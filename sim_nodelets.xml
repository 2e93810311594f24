<!-- pluginlib's multi-library form, so that a merge can move this <library> next to another one in a
     single nodelet_plugins.xml (one <nodelet plugin=...> export in package.xml). -->
<class_libraries>
  <library path="lib/libneurodyn_sim_nodelets">
    <class name="neurodyn/SyntheticCamera" type="neurodyn::SyntheticCamera" base_class_type="nodelet::Nodelet">
      <description>The simulated robot's head camera: renders a scenario with OSMesa, publishes image_raw,
        camera_info, joint_states and ground-truth poses, follows head and arm joint velocity commands.</description>
    </class>
  </library>
</class_libraries>
