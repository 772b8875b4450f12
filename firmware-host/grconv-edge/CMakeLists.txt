# The edge application: camera → GR-ConvNet → grasps on DDS. Its node (capture, inference and publish threads,
# the grasp pipeline, latency windows) is the library grconv::edge_node, which the tests and benchmarks link;
# main.cpp is the program's command line. Headers: "grconv-edge/<file>.hpp".
file(GLOB node_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM node_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(grconv_edge_node STATIC ${node_sources})
add_library(grconv::edge_node ALIAS grconv_edge_node)
target_include_directories(grconv_edge_node PUBLIC ${PROJECT_SOURCE_DIR}/firmware-host)
target_link_libraries(grconv_edge_node PUBLIC grconv::camera grconv::dds grconv::runtime grconv::kernels Threads::Threads)
grconv_warnings(grconv_edge_node)
grconv_program(grconv-edge SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp LIBS grconv::edge_node grconv::program_common CLI11::CLI11)
# --ros1-publish: the ROS 1 side of the overlay, markers and grasps, in builds with ROS 1 only.
if(TARGET grconv::ros1_visuals)
  target_link_libraries(grconv-edge PRIVATE grconv::ros1_visuals)
endif()
