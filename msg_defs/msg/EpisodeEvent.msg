# Start or end of an episode in the world simulator.
uint8 START=0
uint8 END=1
std_msgs/Header header
uint8 event
uint32 episode
string scenario
string paradigm
int32 start_row
int32 start_col
int32 goal_row
int32 goal_col
uint32 rows
uint32 cols
int32 shortest_path      # BFS shortest 4-connected path start -> goal, -1 if none (evaluation only; the planner never sees the map)
string run_id          # the graph run it belongs to (docs/architecture.md); another run's is dropped
# Where the episode's grid sits in frame map (core.mapframe). rows/cols above and every
# row/col of the ring are cells of the robot-frame grid: the map turned so that the robot's
# heading is up (row - 1). Heading 0 (north) is the map itself, as in the inline scenarios.
uint8 heading            # 0 north (+y), 1 east (+x), 2 south, 3 west
float64 resolution       # metres per cell of the published map
float64 origin_x         # metres of the map's lower-left corner in frame map
float64 origin_y
