<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>wheelclimb_view</name>
  <version>0.1.0</version>
  <description>Live view of the wheelclimb diagnostics in Foxglove: live_view node (foxglove-sdk WebSocket server bridging the alarm, lateral velocity, L/V, pulse scores, campaign status and /diagnostics as ros2msg/cdr channels) and a Foxglove layout.</description>
  <maintainer email="engineers@wheelclimb.dev">wheelclimb engineers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>wheelclimb_msgs</exec_depend>
  <exec_depend>wheelclimb_sim</exec_depend>
  <exec_depend>wheelclimb_diag</exec_depend>
  <exec_depend>wheelclimb_bag</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
