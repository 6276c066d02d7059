<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cyborg_test_common</name>
  <version>0.2.0</version>
  <description>Test-only helpers shared by the packages' tests (as rosbag2_test_common): the graph harness and probe, the pytest plugin that isolates a test run's ROS domain, test fixtures.</description>
  <maintainer email="maintainers@cyborg-swarm.org">Cyborg swarm maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>cyborg_msgs</exec_depend>
  <exec_depend>cyborg_common</exec_depend>
  <exec_depend>arena_sim</exec_depend>
  <exec_depend>mocap_bridge</exec_depend>
  <exec_depend>tgi_planner</exec_depend>
  <exec_depend>swarm_bag</exec_depend>
  <exec_depend>swarm_experiment</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pytest</exec_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
