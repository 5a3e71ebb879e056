# One action a in A(s) of the paper (section 3.1): a move of `distance` cells.
# Forward is toward the goal side of the map (row - 1), backward row + 1,
# left column - 1, right column + 1.
uint8 FORWARD=0
uint8 BACKWARD=1
uint8 LEFT=2
uint8 RIGHT=3
std_msgs/Header header
uint32 episode
uint32 step            # lock-step counter, 1 for the first move of an episode
uint8 direction
uint16 distance        # cells, at least 1
string run_id          # the graph run it belongs to (docs/architecture.md); another run's is dropped
