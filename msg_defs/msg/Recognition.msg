# The ART recognizer's answer for one work-space structure (paper, section 3.2).
std_msgs/Header header
uint32 episode
int32 class_id         # output neuron theta (eq. 9)
float64 choice         # its choice value T (eq. 6)
bool new_class         # a new output neuron was created (step 12)
uint32 n_classes       # N, output neurons after this step
bool learned           # the network was updated (working mode keeps learning)
string run_id          # the graph run it belongs to (docs/architecture.md); another run's is dropped
