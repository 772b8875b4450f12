# grconv::camera_views: image and camera_info messages as plain views (standard library only, C++17), the one
# camera header the transports (drivers/ros1, drivers/camera/ros2) share with the camera's decoding.
grconv_library(camera_views)
