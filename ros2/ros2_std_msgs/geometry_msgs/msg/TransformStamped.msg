# header.frame_id: the parent frame; child_frame_id: the frame this transform places in it.
std_msgs/Header header
string child_frame_id
Transform transform
