# sensor_msgs/msg/CompressedImage as ROS 2 defines it: an encoded image (visualization_msgs/Marker.texture).
std_msgs/Header header
string format  # "jpeg", "png"
uint8[] data
