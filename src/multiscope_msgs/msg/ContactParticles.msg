# Contact location particles (CLPs) of one object for the current best pose estimate.
# header.stamp: measurement time of the poke. header.frame_id: the holding arm's end-effector frame.
std_msgs/Header header
# object_id: "tool" or "probe".
string object_id
# points: contact locations in the EE frame, m.
geometry_msgs/Point[] points
# forces: estimated contact force the environment applies to the object at each point, in the EE frame, N.
geometry_msgs/Vector3[] forces
# weights: normalised CLP weights, dimensionless; same length as points and forces.
float64[] weights
