<?xml version="1.0"?>
<!-- commap's ROS 1 part: the pose bridge, the comm map server, commap-bag (ros/README.md). -->
<package format="2">
  <name>commap_ros</name>
  <version>0.1.0</version>
  <description>commap on ROS 1: AMCL pose to the firmware's pose datagram, the communication map as
    services and an OccupancyGrid for rviz, readings to and from rosbags.</description>
  <maintainer email="commap@localhost">commap</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>tf2_ros</depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosbag</exec_depend>
</package>
