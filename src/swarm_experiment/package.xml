<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>swarm_experiment</name>
  <version>0.2.0</version>
  <description>Experiments with the swarm graph: its description, run as node processes (sim_run, real_run, replay) or headless (batch), monitored, measured and reported.</description>
  <maintainer email="maintainers@cyborg-swarm.org">Cyborg swarm maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>cyborg_msgs</exec_depend>
  <exec_depend>cyborg_common</exec_depend>
  <exec_depend>swarm_bag</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <exec_depend>arena_sim</exec_depend>
  <exec_depend>backpack_radio</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>mocap_bridge</exec_depend>
  <exec_depend>onboard_localiser</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>stim_tracker</exec_depend>
  <exec_depend>tgi_planner</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
