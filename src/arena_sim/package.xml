<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>arena_sim</name>
  <version>0.2.0</version>
  <description>Simulated sandy arena: pymunk physics, insect behaviour, terrain, emulated motion capture and a simulated radio base station.</description>
  <maintainer email="maintainers@cyborg-swarm.org">Cyborg swarm maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>cyborg_msgs</exec_depend>
  <exec_depend>cyborg_common</exec_depend>
  <exec_depend>python3-numpy</exec_depend>

  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
