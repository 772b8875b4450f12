# grconv-ros2-view-reader: a plain Cyclone DDS program (no ROS) reading rt/grconv/grasps with the types as ROS 2's
# own .msg files define them: our IDL with std_msgs/Header.frame_id unbounded, the one bound ROS 2 does not have
# (ros2/ros2_std_msgs/tighter_bounds.txt). idlc gives its reader XTypes type information, as any DDS program on
# the robot side built from ROS 2's IDL has (rmw_cyclonedds_cpp sends none). tests/edge/frame_id_bound_test.cpp
# runs it against grconv-edge: it shows whether such a program matches our writer.
set(idl_dir ${CMAKE_CURRENT_BINARY_DIR}/idl)
file(READ ${PROJECT_SOURCE_DIR}/drivers/dds/idl/std_msgs_header.idl header_idl)
set(bounded_member "string<std_msgs::msg::Header_Constants::MAX_FRAME_ID> frame_id;")
string(FIND "${header_idl}" "${bounded_member}" at)
if(at EQUAL -1)
  set(GRCONV_FRAME_ID_BOUNDED 0 CACHE INTERNAL "")  # our IDL is ROS 2's already
else()
  set(GRCONV_FRAME_ID_BOUNDED 1 CACHE INTERNAL "")
  string(REPLACE "${bounded_member}" "string frame_id;" header_idl "${header_idl}")
endif()
file(WRITE ${idl_dir}/std_msgs_header.idl "${header_idl}")
configure_file(${PROJECT_SOURCE_DIR}/drivers/dds/idl/grconv_grasps.idl ${idl_dir}/grconv_grasps.idl COPYONLY)
idlc_generate(TARGET grconv_ros2_view_msgs FILES ${idl_dir}/grconv_grasps.idl ${idl_dir}/std_msgs_header.idl
  WARNINGS no-implicit-extensibility)
add_executable(grconv-ros2-view-reader ros2_view_reader.c)
target_link_libraries(grconv-ros2-view-reader PRIVATE grconv_ros2_view_msgs CycloneDDS::ddsc)
add_subdirectory(bounded)
