# Parameters of the whole artplan graph: `--ros-args --params-file config/artplan.yaml`.
#
# One `/**:` section, so the file works for every node under any namespace
# (`-r __ns:=/robot1`) and a later `-p name:=value` still overrides it (rcl
# prefers a `/**/<node>:` entry over a plain -p, so node sections would shadow -p).
# Parameter names are unique across the nodes; a node ignores the others' names.
# Every value is the node's declared default; each has a description and a range,
# and a value out of range stops the node at start with exit code 2 and the reason.
# The planner's parameters are core.Planner's keyword arguments, the vision node's
# core.VisionSensor's, the recognizer's core.Experience's (knowledge_reading + ShadowedART).

/**:
  ros__parameters:
    # --- world ---
    # scenario YAML file (the planning core's format); required
    scenario_file: ""
    # frame of the map, pose and goal messages
    frame_id: map
    # cell size in metres in the published map and poses [0.001, 1000.0]
    resolution: 1.0
    # largest move distance (cells) accepted from a Move [1, 65535]
    max_move_distance: 256
    # --- vision ---
    # near sensor loop: obstacle flag when an obstacle is within this many cells [1, 64]
    near_range: 1
    # far sensor loop: look-ahead in cells; free_* counts are capped at it [1, 64]
    far_range: 4
    # rows of the robot-relative structure view (the ART input matrix n) [1, 256]
    view_rows: 20
    # columns of the structure view (m) [1, 256]
    view_cols: 20
    # rows of the structure view behind the robot [0, 255]
    rows_behind: 2
    # value of structure-view cells outside the map (0 free, 1 obstacle) [0, 1]
    outside: 0
    # frame of the structure view (robot-relative)
    view_frame_id: base_link
    # largest map side accepted from the map topic [1, 4096]
    max_grid_side: 256
    # --- planner ---
    # cells of a small search step (step 3) [1, 8]
    small_step: 2
    # cells of a larger search step and of a backward move [1, 16]
    large_step: 4
    # moves per episode before it stops with reason 'budget' [1, 100000]
    move_budget: 400
    # moves of the paper's search before goal-directed replanning [1, 100000]
    patience: 150
    # search stops at one cell that count as a loop (then replanning) [2, 1000]
    loop_visits: 4
    # Delta, the length learning parameter of eq. 2 (cells) [1, 8]
    delta: 1
    # eq. 2 corrections per episode before a plan counts as failed [0, 64]
    max_corrections: 3
    # cells a forward plan move may end early before the next turn [0, 16]
    shift_tolerance: 2
    # literal reading: draw R every time step 3 runs
    redraw_each_step: false
    # literal reading: reverse by 4 * step
    literal_reversal: false
    # B in front also when a remembered obstacle is ahead
    memory: true
    # seed of the planner's random generator; -1 = the local computer timer [-1, 9223372036854775807]
    seed: -1
    # phase label of the episode results (train-organized, train-random, test, run)
    phase: run
    # first scenario index of the world's file [0, 1000000]
    start_index: 0
    # stop before this scenario index; -1 = run to the end of the file [-1, 1000000]
    stop_index: -1
    # working mode: the recognizer keeps learning while classifying
    learn: true
    # robot name sent to the recognizer (fleet mode); empty = this namespace
    robot: ""
    # append each episode's full result as a JSON line to this file
    results_file: ""
    # exit (code 0) after the last scenario; false = stay up
    exit_when_done: true
    # wait for the recorder's recorder_ready before the first episode
    wait_for_recorder: false
    # frame_id: shared with the nodes above
    # resolution: shared with the nodes above
    # seconds to wait for the world, vision, recognizer (and recorder) [0.1, 3600.0]
    startup_timeout: 60.0
    # seconds to wait for one service answer before retrying [0.01, 600.0]
    service_timeout: 5.0
    # seconds to wait for a step's move_result and sensor_flags (or an episode's structure view) before re-sending [0.01, 600.0]
    step_timeout: 2.0
    # retries of one wait before the planner gives up (exit code 1) [0, 100000]
    max_retries: 10
    # --- recognizer ---
    # reading of eqs. 15-16 for k: 'careful' or 'printed' (see core/knowledge.py)
    knowledge_reading: careful
    # similarity coefficient (vigilance) rho: T >= rho triggers a neuron (step 11) [0.0, 1.0]
    rho: 0.5
    # learning rate beta of the triggered neuron (eqs. 11-14), in (0, 1] [0.0, 1.0]
    beta: 0.03
    # C_max: most cluster centres the initiation (CCS, eqs. 3-5) seeks [1, 100000]
    c_max: 256
    # depth in cells of the shadowed hidden layer X -> X* [0, 64]
    shadow_depth: 3
    # decay of the shadow per cell, in (0, 1) [0.0, 1.0]
    shadow_decay: 0.6
    # first CCS centre: 'min' or 'max' density
    first_centre: min
    # weight update: 'text' (toward X* at rate beta) or 'printed' (eqs. 11-13)
    update: text
    # distance of the shadow: chessboard, taxicab or euclidean
    shadow_metric: chessboard
    # ShadowedART polarity
    polarity: minority
    # knowledge file: loaded at start if it exists, saved after each commit; empty = memory only
    knowledge_file: ""
    # largest structure-view side accepted [1, 4096]
    max_view_side: 256
    # --- recorder ---
    # folder the bags are written under (bags/<run-name>/)
    bag_dir: bags
    # bag folder name; empty = run-YYYYmmdd-HHMMSS
    run_name: ""
    # seconds to wait after all topics matched before announcing ready (lets the publishers' side of the match settle) [0.0, 10.0]
    ready_grace: 0.3
