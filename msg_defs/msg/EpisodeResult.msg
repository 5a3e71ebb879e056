# The outcome of one episode (one scenario solved by one robot).
std_msgs/Header header
uint32 index
string phase           # train-organized, train-random, test or run
string scenario
string paradigm
bool reached_goal
string stop_reason     # goal, budget or error text
uint32 path_length     # cells moved
uint32 moves
uint32 collisions
float64 total_reward   # U of the executed episode (eq. 1)
int32 class_id
bool new_class
bool used_plan         # the episode followed a stored action plan
bool searched          # the search strategy had to run in this episode
float64 knowledge_level  # k (eqs. 15-16) after this episode
uint32 n_classes       # N after this episode
int32 shortest_path      # BFS shortest path length of the scenario (-1: unreachable), the yardstick for path_length
string run_id          # the graph run it belongs to (docs/architecture.md); another run's is dropped
