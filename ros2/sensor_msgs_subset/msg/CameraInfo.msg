# sensor_msgs/msg/CameraInfo as ROS 2 defines it: meta information for a camera.

std_msgs/Header header # stamp: acquisition time of the image; frame_id: the camera's optical frame

uint32 height
uint32 width

# The distortion model used: "plumb_bob", "rational_polynomial", "equidistant" (sensor_msgs/distortion_models.hpp)
string distortion_model

# The distortion parameters, size depending on the distortion model. For "plumb_bob": (k1, k2, t1, t2, k3).
float64[] d

# Intrinsic camera matrix for the raw (distorted) images, row-major: [fx 0 cx; 0 fy cy; 0 0 1]
float64[9]  k

# Rectification matrix (stereo cameras only)
float64[9]  r

# Projection/camera matrix, row-major 3x4
float64[12] p

uint32 binning_x
uint32 binning_y

RegionOfInterest roi
