# crtk_msgs/StringStamped (crtk_msgs 1.3): a stamped string, the message of a dVRK 2.x arm's
# <namespace>/state_command ("enable", "disable", "home", "pause", "resume").
std_msgs/Header header
string string
