# Object pose particles (OPPs) of one grasped object after a MultiSCOPE update.
# header.stamp: measurement time of the poke that produced this update (end of contact), not the publish time.
# header.frame_id: the holding arm's end-effector frame (e.g. panda_1_hand_tcp).
std_msgs/Header header
# object_id: which object the particles describe, e.g. "tool" or "probe".
string object_id
# particles: object-in-EE pose hypotheses with normalised weights.
Particle[] particles
