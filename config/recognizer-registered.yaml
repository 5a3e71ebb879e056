# The recognizer beyond the paper: structures are centred before shadowing
# (registration: centroid), with the parameters under which every claim of the
# paper's sec. 3.2 holds on the default data, translation and rotation included
# (docs/paper-readings.md, part 2). Pass it after config/artplan.yaml:
#   bringup --params-file config/artplan.yaml --params-file config/recognizer-registered.yaml
#   ros2 run artplan_ros recognizer --ros-args --params-file config/recognizer-registered.yaml
# Equal to artplan_ros.core.art.REGISTERED_PARAMS (a test checks it).
/**:
  ros__parameters:
    registration: centroid
    rho: 0.65
    beta: 0.003
    shadow_depth: 6
    shadow_decay: 0.85
