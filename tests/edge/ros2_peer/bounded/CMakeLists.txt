# The control for ../: the same program built from our own IDL (frame_id bounded), which must match our writer.
idlc_generate(TARGET grconv_ours_view_msgs FILES ${PROJECT_SOURCE_DIR}/drivers/dds/idl/grconv_grasps.idl
  ${PROJECT_SOURCE_DIR}/drivers/dds/idl/std_msgs_header.idl WARNINGS no-implicit-extensibility)
add_executable(grconv-ours-view-reader ../ros2_view_reader.c)
target_link_libraries(grconv-ours-view-reader PRIVATE grconv_ours_view_msgs CycloneDDS::ddsc)
