<!-- polygmap_node alone, for a robot: remap the topics to your drivers' (README "Running on a robot"). -->
<launch>
  <arg name="config_file" default="" doc="YAML overriding config/default.yaml (same format as polygmap --config)"/>
  <arg name="gait" default="DS"/>
  <arg name="lio_latency" default="-1" doc="known LIO latency, s (-1: use the receipt time)"/>
  <arg name="wait_for_initial_pose" default="false"/>
  <node pkg="polygmap" type="polygmap_node" name="polygmap" output="screen" required="true"
>
    <param name="config_file" value="$(arg config_file)"/>
    <param name="gait" value="$(arg gait)"/>
    <param name="lio_latency" value="$(arg lio_latency)"/>
    <param name="wait_for_initial_pose" value="$(arg wait_for_initial_pose)"/>
    <param name="odom_frame" value="odom"/>
    <param name="base_frame" value="base_link"/>
    <!-- <remap from="depth/image" to="/camera/aligned_depth_to_color/image_raw"/> -->
    <!-- <remap from="depth/camera_info" to="/camera/aligned_depth_to_color/camera_info"/> -->
  </node>
</launch>
