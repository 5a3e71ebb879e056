# What the simulated vision sensor sees from the robot (paper, section 3.1).
# The sensor runs two loops: the near loop reports contact-range obstacles (the
# front/left/right flags the search strategy branches on), the far loop looks
# further ahead. free_* count free cells before the first obstacle or the map
# edge in each direction, capped at far_range.
std_msgs/Header header
uint32 episode
uint32 step            # lock-step counter: the move this reading follows (0 = episode start)
int32 row              # robot cell the reading was taken at
int32 col
bool front             # near loop: obstacle within near_range cells
bool left
bool right
bool back
bool far_front         # far loop: obstacle within far_range cells
bool far_left
bool far_right
bool far_back
uint16 free_front
uint16 free_left
uint16 free_right
uint16 free_back
uint16 near_range
uint16 far_range
# The world's answer to move `step` (its MoveResult, forwarded by vision), so the
# planner wakes once per step: the lock-step loop is the ring planner -> world ->
# vision -> planner. Step 0 (episode start) follows no move: all zero.
uint8 direction        # the move's direction (Move.FORWARD ...)
uint16 requested       # cells asked for
uint16 moved           # cells actually moved
bool collision         # the move stopped at contact
bool reached_goal
string run_id          # the graph run it belongs to (docs/architecture.md); another run's is dropped
