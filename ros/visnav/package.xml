<?xml version="1.0"?>
<!-- The ROS 1 package of visnav's node, so roslaunch finds it: the build copies this folder, with
     the visnav_ros executable, to <build>/ros/visnav (export ROS_PACKAGE_PATH=<build>/ros). -->
<package format="2">
  <name>visnav</name>
  <version>0.1.0</version>
  <description>Vision-based navigation and visual servoing of differential-drive robots: the
    visnav_ros node runs any drivable visnav system on a camera and commands cmd_vel.</description>
  <maintainer email="visnav@example.org">visnav</maintainer>
  <license>MIT</license>
  <exec_depend>roscpp</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>cv_bridge</exec_depend>
  <exec_depend>message_filters</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
</package>
