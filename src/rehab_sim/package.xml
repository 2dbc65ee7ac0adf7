<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypelayout="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rehab_sim</name>
  <version>0.1.0</version>
  <description>Simulated knee orthosis and LOPES exoskeleton (MuJoCo) that stand in for real drivers.</description>
  <maintainer email="rehab-stack@example.org">Rehab stack maintainers</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rehab_common</exec_depend>
  <exec_depend>rehab_msgs</exec_depend>
  <exec_depend>rehab_description</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>rehab_control</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
