# The edge application: camera → GR-ConvNet → grasps on DDS. Its node (capture, inference and publish threads,
# the grasp pipeline, latency windows) is the library grconv::edge_node, which the tests and benchmarks link;
# main.cpp is the program's command line. Headers: "grconv-edge/<file>.hpp".
file(GLOB node_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM node_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(grconv_edge_node STATIC ${node_sources})
add_library(grconv::edge_node ALIAS grconv_edge_node)
target_include_directories(grconv_edge_node PUBLIC ${PROJECT_SOURCE_DIR}/firmware-host)
target_link_libraries(grconv_edge_node PUBLIC grconv::camera grconv::camera_ros2 grconv::dds grconv::runtime
  grconv::kernels grconv::program_common Threads::Threads)
grconv_warnings(grconv_edge_node)
grconv_program(grconv-edge SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp LIBS grconv::edge_node grconv::program_common CLI11::CLI11)
# The edge node's ROS 1 support: the ros1:NS camera source and --ros1-publish (the overlay, markers and grasps
# for ROS 1's RViz). Off, the edge node links no roscpp (an edge package without ROS 1 dependencies).
include(CMakeDependentOption)
cmake_dependent_option(GRCONV_EDGE_ROS1 "grconv-edge with its ROS 1 camera source and --ros1-publish" ON
  "GRCONV_WITH_ROS1" OFF)
if(GRCONV_EDGE_ROS1)
  target_link_libraries(grconv_edge_node PUBLIC grconv::camera_ros1)
  target_link_libraries(grconv-edge PRIVATE grconv::ros1_visuals)
endif()
