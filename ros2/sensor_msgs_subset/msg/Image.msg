# sensor_msgs/msg/Image as ROS 2 defines it: an uncompressed image, (0,0) at the top-left.

std_msgs/Header header # stamp: acquisition time of the image; frame_id: the camera's optical frame

uint32 height                # image height, that is, number of rows
uint32 width                 # image width, that is, number of columns

string encoding       # pixel encoding: channel meaning, ordering, size (include/sensor_msgs/image_encodings.hpp)

uint8 is_bigendian    # is this data bigendian?
uint32 step           # full row length in bytes
uint8[] data          # actual matrix data, size is (step * rows)
