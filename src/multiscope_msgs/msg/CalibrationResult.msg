# Result of end-effector-to-end-effector ICP calibration of the second arm's base.
# header.stamp: time of the last sample used. header.frame_id: the world frame the base poses are expressed in.
std_msgs/Header header
# arm: name of the arm whose base pose is corrected (e.g. "panda_2").
string arm
# base_correction: transform that sends the nominal base pose to the corrected one, applied on the left
# (world_T_base_corrected = base_correction * world_T_base_nominal). Translation in m.
geometry_msgs/Transform base_correction
# rms_before_m / rms_after_m: RMS distance between the two arms' point clouds of the shared frame, m.
float64 rms_before_m
float64 rms_after_m
# sample_count: joint-state pairs used.
uint32 sample_count
