# Health and progress of the MultiSCOPE estimator node, published after every update and at 1 Hz.
# header.stamp: node clock time of publication. header.frame_id: empty.
std_msgs/Header header
# state: one of the STATE_* constants below.
uint8 STATE_UNCONFIGURED=0
uint8 STATE_WAITING=1
uint8 STATE_IN_CONTACT=2
uint8 STATE_UPDATING=3
uint8 STATE_ERROR=4
uint8 state
# pokes_processed: MultiSCOPE updates completed since the last reset.
uint32 pokes_processed
# last_update_duration_s: wall-clock duration of the last update, s.
float64 last_update_duration_s
# memory_dropped: one flag per processed poke; true where that poke was excluded from memory scoring (dropout).
bool[] memory_dropped
# input_names: names of the inputs counted below (e.g. "panda_1/joint_states", "panda_1/wrench").
string[] input_names
# received / rejected: messages received and rejected per input, same order as input_names.
uint64[] received
uint64[] rejected
# rejection_reasons / rejection_counts: counters per rejection kind (e.g. "nan_wrench", "frame_id_mismatch").
string[] rejection_reasons
uint64[] rejection_counts
