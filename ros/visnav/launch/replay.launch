<!-- A bag (written by visnav run with its bag option, or recorded on a robot) played into the node:
       roslaunch visnav replay.launch bag:=$PWD/run.bag scenario:=epipolar-homing [rviz:=true]
     Only the camera topics are played (the bag's own cmd_vel would collide with the node's);
     the node sees every image (queue_size 200) and waits for each (frame_timeout 5 s), as
     visnav drive does on a bag camera (docs/ros.md). -->
<launch>
  <arg name="bag"/>
  <arg name="scenario" default="epipolar-homing"/>
  <arg name="rviz" default="false"/>
  <node pkg="visnav" type="visnav_ros" name="visnav" output="screen" required="true">
    <param name="scenario" value="$(arg scenario)"/>
    <param name="queue_size" value="200"/>
    <param name="frame_timeout" value="5.0"/>
    <remap from="image" to="/camera/image_raw"/>
    <remap from="camera_info" to="/camera/camera_info"/>
    <remap from="goal_image" to="/visnav/goal_image"/>
  </node>
  <node pkg="rosbag" type="play" name="play" output="screen"
        args="--wait-for-subscribers $(arg bag) --topics /camera/image_raw /camera/camera_info /visnav/goal_image"/>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find visnav)/rviz/visnav.rviz"/>
</launch>
