cmake_minimum_required(VERSION 3.16)
project(artplan_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(nav_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(action_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/SensorFlags.msg"
  "msg/Move.msg"
  "msg/MoveResult.msg"
  "msg/ActionPlan.msg"
  "msg/Recognition.msg"
  "msg/EpisodeEvent.msg"
  "msg/EpisodeResult.msg"
  "srv/Classify.srv"
  "srv/CommitEpisode.srv"
  "srv/StartEpisode.srv"
  "srv/Resume.srv"
  "srv/SwitchKnowledge.srv"
  "action/Navigate.action"
  DEPENDENCIES std_msgs nav_msgs geometry_msgs action_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
