# An action plan Pl(lm(d), rm(d), fm(d), bm(d)) (paper, section 3.1): the ordered
# moves that led to the goal for one work-space structure class, with its total
# reward U_j (eq. 1).
std_msgs/Header header
int32 class_id
string scenario        # the scenario the plan was learned or last refined on
Move[] moves
float64 total_reward
uint32 path_length     # cells the plan moves in all
uint32 uses            # episodes that have followed this plan
string run_id          # the graph run it belongs to (docs/architecture.md); another run's is dropped
