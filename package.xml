<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>artplan_ros</name>
  <version>0.1.0</version>
  <description>Intelligent robot planning by reinforcement learning and a modified fuzzy ART network with a shadowed hidden layer (Jerbic, Grolinger and Vranjes), as a ROS 2 node graph.</description>
  <maintainer email="maintainers@artplan.dev">artplan_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every module artplan_ros imports at run time, with its rosdep key
       (test/test_layout.py checks this list against the package's imports). -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>artplan_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <!-- rosbags (bag writing and reading) is on PyPI only: the key follows rosdep's
       "-pip" convention; where a rosdistro lacks it, `pip install rosbags` (README). -->
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <!-- the live view (foxglove-sdk) is on PyPI only: the "-pip" convention as for rosbags -->
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-sklearn</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-catkin-pkg</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>builtin_interfaces</test_depend>
  <test_depend>python3-websockets</test_depend>
  <test_depend>action_msgs</test_depend>
  <!-- on PyPI only (see requirements.in): the "-pip" convention as for rosbags -->
  <test_depend>python3-mcap-pip</test_depend>
  <test_depend>python3-mcap-ros2-support-pip</test_depend>
  <test_depend>python3-artlib-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
