<!-- visnav's fov-path-ibvs system on a camera (docs/ros.md):
       roslaunch visnav fov-path-ibvs.launch [scenario:=FILE.yaml] [camera:=/camera] [goal_image:=FILE.png]
     The camera driver publishes $(arg camera)/image_raw and $(arg camera)/camera_info (usb_cam,
     uvc_camera style); the base listens on cmd_vel. Without goal_image the node takes the goal
     from the goal_image topic (latched). -->
<launch>
  <arg name="scenario" default="fov-path-region-iii"/>
  <arg name="camera" default="/camera"/>
  <arg name="goal_image" default=""/>
  <arg name="use_camera_info" default="true"/>
  <arg name="cmd_vel" default="/cmd_vel"/>
  <node pkg="visnav" type="visnav_ros" name="visnav" output="screen" required="true">
    <param name="scenario" value="$(arg scenario)"/>
    <param name="goal_image" value="$(arg goal_image)"/>
    <param name="use_camera_info" value="$(arg use_camera_info)"/>
    <remap from="image" to="$(arg camera)/image_raw"/>
    <remap from="camera_info" to="$(arg camera)/camera_info"/>
    <remap from="goal_image" to="/visnav/goal_image"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
  </node>
</launch>
