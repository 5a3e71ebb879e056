# The artplan node graph, written once:
#   ros2 launch artplan_ros artplan.launch.yaml scenario_file:=<scenarios.yaml> [namespace:=/robot1]
# bringup, graph.run_graph and the fleet read this same file (artplan_ros/launch_file.py), so it
# uses only the subset that interpreter knows: `arg` (name, default) and `node` (pkg, exec, name,
# namespace, param `from:` or name/value, remap from/to), with $(var NAME) and
# $(find-pkg-share PKG). bringup starts the recorder only with --record; ros2 launch starts all five.
# A fleet robot is this file with namespace:=/robotN and the three recognizer services remapped.
launch:
- arg:
    name: namespace
    default: ""
- arg:
    name: params_file
    default: $(find-pkg-share artplan_ros)/config/artplan.yaml
- arg:
    name: scenario_file
    default: ""
- arg:
    name: classify
    default: classify
- arg:
    name: commit_episode
    default: commit_episode
- arg:
    name: resume
    default: resume
- node:
    pkg: artplan_ros
    exec: recorder
    name: recorder
    namespace: $(var namespace)
    param:
    - from: $(var params_file)
- node:
    pkg: artplan_ros
    exec: recognizer
    name: recognizer
    namespace: $(var namespace)
    param:
    - from: $(var params_file)
- node:
    pkg: artplan_ros
    exec: world
    name: world
    namespace: $(var namespace)
    param:
    - from: $(var params_file)
    - name: scenario_file
      value: $(var scenario_file)
- node:
    pkg: artplan_ros
    exec: vision
    name: vision
    namespace: $(var namespace)
    param:
    - from: $(var params_file)
- node:
    pkg: artplan_ros
    exec: planner
    name: planner
    namespace: $(var namespace)
    param:
    - from: $(var params_file)
    remap:
    - from: classify
      to: $(var classify)
    - from: commit_episode
      to: $(var commit_episode)
    - from: resume
      to: $(var resume)
