<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>grasp_printer</name>
  <version>0.1.0</version>
  <description>The smallest rclcpp subscriber of grconv-edge's grasps (docs/ros2.md).</description>
  <maintainer email="grconv-edge@example.invalid">grconv-edge</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <depend>rclcpp</depend>
  <depend>grconv_msgs</depend>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
