<!-- commap beside a TurtleBot 2's bring-up: the pose bridge (AMCL's pose to the commap firmware on
     this laptop), the comm map server (a leader's map to rviz and other nodes) and, given the
     team key, the team's status.
     Start after the usual bring-up, e.g.
       roslaunch turtlebot_bringup minimal.launch
       roslaunch turtlebot_navigation amcl_demo.launch map_file:=/maps/floor.yaml
       roslaunch commap_ros commap.launch robot_id:=0 map_yaml:=/maps/floor.yaml comm_map:=/var/lib/commap/map-0.cmap
     The firmware's robot.toml needs the [pose] table (port = pose_port) to take these poses. -->
<launch>
  <arg name="robot_id" doc="this robot's commap id (robot.id in robot.toml)"/>
  <arg name="map_yaml" doc="the map map_server serves (walls, and the grid's geometry)"/>
  <arg name="comm_map" default="/var/lib/commap/map-$(arg robot_id).cmap" doc="the .cmap a leader writes"/>
  <arg name="pose_source" default="amcl" doc="amcl (/amcl_pose) or tf (map -> base_frame)"/>
  <arg name="pose_topic" default="/amcl_pose"/>
  <arg name="base_frame" default="base_footprint"/>
  <arg name="pose_port" default="47710" doc="pose.port of robot.toml"/>
  <arg name="max_age" default="0.5" doc="seconds; older poses are not sent (pose.max_age_ms)"/>
  <arg name="grid_value" default="p_link" doc="p_link or mean"/>
  <arg name="team_key" default="" doc="the team key file: set it to publish the team's status"/>
  <arg name="radio_port" default="47700" doc="radio.port of robot.toml"/>

  <group ns="commap">
    <node pkg="commap_ros" type="pose_bridge" name="pose_bridge" output="screen" respawn="true">
      <param name="robot_id" value="$(arg robot_id)"/>
      <param name="source" value="$(arg pose_source)"/>
      <param name="pose_topic" value="$(arg pose_topic)"/>
      <param name="base_frame" value="$(arg base_frame)"/>
      <param name="port" value="$(arg pose_port)"/>
      <param name="max_age" value="$(arg max_age)"/>
    </node>
    <node pkg="commap_ros" type="comm_map_server" name="comm_map" output="screen" respawn="true">
      <param name="map_file" value="$(arg comm_map)"/>
      <param name="env" value="$(arg map_yaml)"/>
      <param name="grid_value" value="$(arg grid_value)"/>
    </node>
    <node if="$(eval arg('team_key') != '')" pkg="commap_ros" type="team_status" name="team_status"
          output="screen" respawn="true">
      <param name="team_key" value="$(arg team_key)"/>
      <param name="port" value="$(arg radio_port)"/>
    </node>
  </group>
</launch>
