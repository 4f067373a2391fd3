<?xml version="1.0"?>
<!-- commap's ROS 1 part: the pose bridge, the comm map server, the team status, commap-bag
     (ros/README.md). It is used from a checkout through ROS_PACKAGE_PATH: `make ros` generates its
     messages with genpy, so there is no catkin build. -->
<package format="2">
  <name>commap_ros</name>
  <version>0.1.0</version>
  <description>commap on ROS 1: AMCL pose to the firmware's pose datagram, the communication map as
    services and an OccupancyGrid for rviz, readings to and from rosbags.</description>
  <maintainer email="commap@localhost">commap</maintainer>
  <license>see the repository</license>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2_ros</depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>rosbag</exec_depend>
</package>
