# The estimator's recommendation of the next poke (core/policy.py), published after every update.
#
# header.stamp: the measurement stamp of the poke whose update made it (or of the configuration, before any).
# header.frame_id: the tool arm's EE frame; every point and direction below is in it.
# The probe should move along the line through `point` in the direction `approach` until it touches the tool
# (a real cell executes it so; the contact then lands where the true tool is, not where the estimate believes it).
std_msgs/Header header

geometry_msgs/Point point          # m: where the current estimate puts the tool's surface on the line
geometry_msgs/Vector3 approach     # unit: the direction the probe moves along (into the tool)
float64 expected_information       # nats: Gaussian information of the predicted outcome over the particles
float64 hit_fraction               # [0, 1]: weighted fraction of the particles for which the line meets the tool
# unit, in the PROBE arm's EE frame (not header.frame_id): the cell holds this direction along `approach`, so the
# probe leads with its point farthest along it, a point of its rounded tip turned from its end (core/probe_touch.py).
# All zeros: no preference, the cell's default (the probe's axis along the approach, touching with the tip's end).
geometry_msgs/Vector3 probe_lead

bool stop                          # true: further pokes are not expected to help (the stopping rule)
string stop_reason                 # one line: why (or why not) to stop

# the whole ranking, best first (the first entry is the recommendation above); same frame and units
geometry_msgs/Point[] ranked_points
geometry_msgs/Vector3[] ranked_approaches
float64[] ranked_information
