# Frame sources the edge node ships: Cornell/Jacquard/replay folders, V4L2 cameras; pacing, pairing and intrinsics
# look-up. Runtime libraries only: the edge node does not link the offline tools. The sources that need a
# transport are targets of their own, which a program links only when it is built with them, and which add their
# kind to open_source() (frame_source.hpp, add_source_kind):
#   views/      grconv::camera_views      a transport's image and camera_info messages as plain views (header only)
#   ros2/       grconv::camera_ros2       ros2:NS, a ROS 2 camera driver's topics over DDS
#   ros1/       grconv::camera_ros1       ros1:NS, a ROS 1 camera driver's topics (roscpp)
#   synthetic/  grconv::camera_synthetic  the scene generator as a camera, for tests and benchmarks
add_subdirectory(views)
grconv_library(camera DEPS grconv::runtime grconv::calib grconv::camera_views ${OpenCV_LIBS}
  EXCLUDE "/synthetic/" "/ros2/" "/ros1/" "/views/")
if(GRCONV_WITH_DDS)
  add_subdirectory(ros2)
endif()
if(GRCONV_WITH_ROS1)
  add_subdirectory(ros1)
endif()
add_subdirectory(synthetic)
