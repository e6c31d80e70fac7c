# One weighted pose hypothesis (same shape as nav2_msgs/Particle).
# pose: the object's frame expressed in the holding arm's end-effector frame
#       (the frame_id of the enclosing ParticleCloud header). Position in m, orientation a unit quaternion.
geometry_msgs/Pose pose
# weight: normalised importance weight, dimensionless, in [0, 1]; the weights of one cloud sum to 1.
float64 weight
