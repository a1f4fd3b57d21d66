# crtk_msgs/OperatingState (crtk_msgs 1.3): an arm's CRTK operating state, as a dVRK 2.x arm
# publishes it on <namespace>/operating_state. Field names, types and order are those of
# crtk_msgs 1.3: ROS 1 compares the MD5 sum of this definition when a subscriber connects.
# state is one of DISABLED, ENABLED, PAUSED, FAULT.
std_msgs/Header header
string state
bool is_homed
bool is_busy
