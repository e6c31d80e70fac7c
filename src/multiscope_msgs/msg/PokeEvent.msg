# One detected poke (contact interval) between the two held objects.
# header.stamp: measurement time of the end of contact. header.frame_id: empty (the wrenches carry their own frames).
std_msgs/Header header
# index: 0-based count of pokes since the last reset.
uint32 index
# start, end: measurement times of contact onset and release (stamps of the wrench samples).
builtin_interfaces/Time start
builtin_interfaces/Time end
# tool_frame_id / probe_frame_id: frames the mean wrenches below are expressed in (each arm's EE/stiffness frame).
string tool_frame_id
string probe_frame_id
# tool_wrench / probe_wrench: zeroed (pre-contact bias removed) mean wrench during contact, N and N*m,
# libfranka sign convention (force the robot applies to the environment is positive).
geometry_msgs/Wrench tool_wrench
geometry_msgs/Wrench probe_wrench
# tool_wrench_covariance / probe_wrench_covariance: 6x6 row-major covariance of the static pre-contact signal
# (Sigma_m), order (Fx, Fy, Fz, Tx, Ty, Tz); units N^2, N^2*m, N^2*m^2.
float64[36] tool_wrench_covariance
float64[36] probe_wrench_covariance
