<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypelayout="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rehab_scenarios</name>
  <version>0.1.0</version>
  <description>Scenario runner (graphs started without ros2 launch), session metrics and plots.</description>
  <maintainer email="rehab-stack@example.org">Rehab stack maintainers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rehab_common</exec_depend>
  <exec_depend>rehab_session</exec_depend>
  <!-- imported by the analyses/benches, and their nodes are the ones the scenarios start -->
  <exec_depend>rehab_msgs</exec_depend>
  <exec_depend>rehab_control</exec_depend>
  <exec_depend>rehab_description</exec_depend>
  <exec_depend>rehab_estimation</exec_depend>
  <exec_depend>rehab_sim</exec_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
