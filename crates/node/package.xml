<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<!-- The ROS package of the node: built by colcon with colcon-ros-cargo
     (`cargo ament-build`), which installs the binaries of this Cargo package
     to lib/rotor_rig/ and [package.metadata.ros] install_to_share of
     Cargo.toml (the launch file, the configurations and scenarios) to
     share/rotor_rig/. The Cargo package name must equal <name>. -->
<package format="3">
  <name>rotor_rig</name>
  <version>0.2.0</version>
  <description>The virtual dual-rotor aero-engine test rig as a ROS 2 node: displacement and accelerometer blocks, rig state, /clock and /diagnostics; speed, damper and defect commands.</description>

  <maintainer email="rotor-rig@example.com">rotor-rig maintainers</maintainer>

  <license>Apache-2.0</license>

  <!-- The node speaks CDR itself (no generated Rust bindings); its peers
       need the interface package, hence a run dependency only. -->
  <exec_depend>rotor_rig_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>

  <export>
    <build_type>ament_cargo</build_type>
  </export>
</package>
