# The world's answer to a Move: where the robot ended and whether the move was
# limited by an obstacle or the map edge (a collision: the move stops at contact).
std_msgs/Header header
uint32 episode
uint32 step
uint8 direction
uint16 requested       # cells asked for
uint16 moved           # cells actually moved
bool collision
int32 row
int32 col
bool reached_goal
string run_id          # the graph run it belongs to (docs/architecture.md); another run's is dropped
