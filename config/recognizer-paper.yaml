# The recognizer as the paper's text reads (ShadowedART's constructor defaults:
# no registration, rho 0.5, C_max 256, shadow depth 3, decay 0.6) with the full
# 20 x 20 structure view. The graph's default (config/artplan.yaml) is the
# generalising recognizer chosen for issue 13 (docs/paper-readings.md, part 2).
# Pass it after config/artplan.yaml:
#   bringup --params-file config/artplan.yaml --params-file config/recognizer-paper.yaml
# Equal to artplan_ros.core.art.PAPER_PARAMS + view_cols 20 (a test checks it).
/**:
  ros__parameters:
    registration: none
    rho: 0.5
    beta: 0.03
    c_max: 256
    shadow_depth: 3
    shadow_decay: 0.6
    view_cols: 20
