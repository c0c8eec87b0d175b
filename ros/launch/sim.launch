<!-- The whole system without a robot: polygmap_sim_bridge (a scenario's scripted walk in MuJoCo,
     simulated time on /clock) + polygmap_node + RViz (depth image, polygons, footholds, plan). -->
<launch>
  <arg name="scenario" default="stairs_10"/>
  <arg name="config_file" default=""/>
  <arg name="gait" default="DS"/>
  <arg name="rate" default="1.0" doc="real-time factor of the bridge (0: as fast as rendering allows)"/>
  <arg name="duration" default="0" doc="simulated seconds (0: the whole walk)"/>
  <arg name="rviz" default="true"/>
  <param name="/use_sim_time" value="true"/>
  <node pkg="polygmap" type="polygmap_sim_bridge" name="polygmap_sim_bridge" output="screen">
    <param name="scenario" value="$(arg scenario)"/>
    <param name="config_file" value="$(arg config_file)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="duration" value="$(arg duration)"/>
    <param name="min_subscribers" value="1"/>
  </node>
  <node pkg="polygmap" type="polygmap_node" name="polygmap" output="screen" required="true">
    <param name="config_file" value="$(arg config_file)"/>
    <param name="gait" value="$(arg gait)"/>
    <param name="lio_latency" value="0.05"/>  <!-- sim.lio.latency -->
    <param name="wait_for_initial_pose" value="true"/>
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find polygmap)/rviz/polygmap.rviz"/>
</launch>
