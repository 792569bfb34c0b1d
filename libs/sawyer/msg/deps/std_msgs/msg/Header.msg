# Copy of the field list of std_msgs/Header (for gencpp; MD5 checked against the installed header at build time)
uint32 seq
time stamp
string frame_id
