# One GoogleTest binary per sub-folder (tests/<area>/*.cpp -> test_<area>).
include(GoogleTest)
file(GLOB test_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
set(libs grconv::tools grconv::calib grconv::robot grconv::camera grconv::camera_synthetic grconv::can GTest::gtest_main GTest::gmock
  nlohmann_json::nlohmann_json)
if(GRCONV_WITH_DDS)
  list(APPEND libs grconv::dds grconv::edge_node grconv::controller)
endif()
if(GRCONV_WITH_TRAINING)
  list(APPEND libs grconv::train)
endif()
foreach(dir IN LISTS test_dirs)
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(area ${dir} NAME)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${dir}/*.cpp)
  if(area STREQUAL "common" OR NOT sources OR (NOT GRCONV_WITH_DDS AND EXISTS ${dir}/NEEDS_DDS)
     OR (NOT TARGET grconv::ros1 AND EXISTS ${dir}/NEEDS_ROS1))
    continue()
  endif()
  add_executable(test_${area} ${sources})
  target_link_libraries(test_${area} PRIVATE ${libs})
  if(EXISTS ${dir}/NEEDS_ROS1)
    target_link_libraries(test_${area} PRIVATE grconv::ros1)
    set_target_properties(test_${area} PROPERTIES CXX_STANDARD 17)  # roscpp's message headers (drivers/ros1)
    target_compile_definitions(test_${area} PRIVATE GRCONV_ROS1_PYTHONPATH="${GRCONV_ROS1_PYTHONPATH}"
      GRCONV_ROS1_MSG_DIR="${PROJECT_SOURCE_DIR}/drivers/ros1/msg")
  endif()
  target_include_directories(test_${area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/firmware-host)
  target_compile_definitions(test_${area} PRIVATE
    GRCONV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GRCONV_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    GRCONV_BIN_DIR="${PROJECT_BINARY_DIR}/firmware-host")
  grconv_warnings(test_${area})
  # Tests run the programs as real processes: build them first.
  foreach(program grconv grconv-edge grconv-echo grconv-controller grconv-sim-baxter grconv-can-drive-sim
      grconv-camera-replay grconv-calibrate-cell)
    if(TARGET ${program})
      add_dependencies(test_${area} ${program})
    endif()
  endforeach()
  gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endforeach()
if(TARGET test_bench)
  target_link_libraries(test_bench PRIVATE grconv::bench_peak)
endif()

# The C++ files follow .clang-format (scripts/format_check.sh), checked with the rest of the quick suite.
find_program(GRCONV_CLANG_FORMAT clang-format)
if(GRCONV_CLANG_FORMAT)
  add_test(NAME format_check COMMAND ${PROJECT_SOURCE_DIR}/scripts/format_check.sh)
  set_tests_properties(format_check PROPERTIES ENVIRONMENT "CLANG_FORMAT=${GRCONV_CLANG_FORMAT}")
endif()

# test_ros1's rospy client of the ROS 1 visuals (tests/ros1/visuals_test.cpp) imports our generated grconv_msgs.
if(TARGET test_ros1 AND TARGET grconv::ros1_visuals)
  add_dependencies(test_ros1 grconv_ros1_grconv_msgs)
  target_compile_definitions(test_ros1 PRIVATE GRCONV_ROS1_VISUALS_PYTHONPATH="${GRCONV_ROS1_VISUALS_PYTHONPATH}")
  # ros1/grconv_msgs has the fields of ros2/grconv_msgs (genmsg and rosidl_adapter parse each side).
  add_test(NAME ros1_grconv_msgs_match_ros2 COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/ros1/ros1_msgs_check.py
    ${PROJECT_SOURCE_DIR})
endif()

# test_edge's peer without our IDL bounds (tests/edge/dds_bounds_test.cpp).
if(TARGET test_edge)
  idlc_generate(TARGET test_edge_peer_msgs FILES ${CMAKE_CURRENT_SOURCE_DIR}/edge/idl/unbounded_peer.idl
    WARNINGS no-implicit-extensibility)
  target_link_libraries(test_edge PRIVATE test_edge_peer_msgs)
  # A plain DDS reader with ROS 2's unbounded frame_id (tests/edge/frame_id_bound_test.cpp).
  add_subdirectory(edge/ros2_peer)
  add_dependencies(test_edge grconv-ros2-view-reader grconv-ours-view-reader)
  target_compile_definitions(test_edge PRIVATE GRCONV_ROS2_VIEW_READER="$<TARGET_FILE:grconv-ros2-view-reader>"
    GRCONV_OURS_VIEW_READER="$<TARGET_FILE:grconv-ours-view-reader>" GRCONV_FRAME_ID_BOUNDED=${GRCONV_FRAME_ID_BOUNDED})
endif()

# The ROS 2 message package (ros2/grconv_msgs) and the DDS IDL describe the same types: scripts/rosidl_check.py
# compares them with Debian's rosidl_adapter/rosidl_parser, and tests/ros2 shows that it catches differences.
# Always registered: scripts/setup.sh installs python3-rosidl, so a machine without it fails the check (with
# the import error) rather than skipping it.
find_program(GRCONV_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(GRCONV_SYSTEM_PYTHON3)
  execute_process(COMMAND ${GRCONV_SYSTEM_PYTHON3} -c "import rosidl_adapter.parser, rosidl_parser.parser"
    RESULT_VARIABLE rosidl_missing OUTPUT_QUIET ERROR_QUIET)
  if(rosidl_missing)
    message(WARNING "rosidl check: /usr/bin/python3 has no rosidl_adapter/rosidl_parser (scripts/setup.sh installs "
                    "python3-rosidl); its tests will fail")
  endif()
endif()
if(GRCONV_SYSTEM_PYTHON3)
  file(GLOB grconv_msgs_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/ros2/grconv_msgs/msg/*.msg)
  set(rosidl_args)  # std_msgs/Header.frame_id's bound is accepted by ros2/ros2_std_msgs/tighter_bounds.txt
  foreach(idl grconv_grasps grconv_robot std_msgs_header)
    list(APPEND rosidl_args --idl ${PROJECT_SOURCE_DIR}/drivers/dds/idl/${idl}.idl)
  endforeach()
  foreach(msg IN LISTS grconv_msgs_files)
    list(APPEND rosidl_args --msg grconv_msgs:${msg})
  endforeach()
  add_test(NAME rosidl_check_grconv_msgs COMMAND ${GRCONV_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/rosidl_check.py
    ${rosidl_args})
  add_test(NAME rosidl_check_catches_differences
    COMMAND ${GRCONV_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/ros2/rosidl_check_test.py)
  # ROS 2's own C++ generator on grconv_msgs, and a program compiled against the generated headers.
  add_test(NAME ros2_cpp_generation COMMAND ${GRCONV_SYSTEM_PYTHON3}
    ${PROJECT_SOURCE_DIR}/tests/ros2/ros2_cpp_generation_test.py ${PROJECT_SOURCE_DIR})
  # The ros2: camera source's sensor_msgs IDL against ROS 2's own definitions (ros2/sensor_msgs_subset).
  set(sensor_msgs_dir ${PROJECT_SOURCE_DIR}/ros2/sensor_msgs_subset/msg)
  add_test(NAME rosidl_sensor_msgs COMMAND ${GRCONV_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/rosidl_check.py
    --idl ${PROJECT_SOURCE_DIR}/drivers/dds/idl/sensor_msgs.idl
    --msg sensor_msgs:${sensor_msgs_dir}/Image.msg --msg sensor_msgs:${sensor_msgs_dir}/CameraInfo.msg
    --msg sensor_msgs:${sensor_msgs_dir}/RegionOfInterest.msg --msg sensor_msgs:${sensor_msgs_dir}/CompressedImage.msg
    --allow-tighter-bound std_msgs/Header.frame_id)
  # What RViz reads (overlay, markers, target pose, TF) against ROS 2's own definitions (ros2/ros2_std_msgs).
  set(std_msgs_dir ${PROJECT_SOURCE_DIR}/ros2/ros2_std_msgs)
  set(viz_args)
  foreach(idl sensor_msgs geometry_msgs tf2_msgs visualization_msgs)
    list(APPEND viz_args --idl ${PROJECT_SOURCE_DIR}/drivers/dds/idl/${idl}.idl)
  endforeach()
  foreach(m Image CameraInfo RegionOfInterest CompressedImage)
    list(APPEND viz_args --msg sensor_msgs:${sensor_msgs_dir}/${m}.msg)
  endforeach()
  add_test(NAME rosidl_viz_msgs COMMAND ${GRCONV_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/rosidl_check.py ${viz_args}
    --msg visualization_msgs:${std_msgs_dir}/visualization_msgs/msg/MarkerArray.msg
    --msg tf2_msgs:${std_msgs_dir}/tf2_msgs/msg/TFMessage.msg
    --msg geometry_msgs:${std_msgs_dir}/geometry_msgs/msg/PoseStamped.msg)
  set_tests_properties(rosidl_check_grconv_msgs rosidl_check_catches_differences rosidl_sensor_msgs
    rosidl_viz_msgs ros2_cpp_generation PROPERTIES TIMEOUT 300)
endif()

# A field added to a DDS message and not to every conversion fails to build (drivers/dds/field_count.hpp): idlc
# on copies of the IDL in the build tree, then messages.cpp, json.cpp and received.cpp compiled against them.
if(GRCONV_WITH_DDS AND GRCONV_SYSTEM_PYTHON3)
  find_program(GRCONV_IDLC idlc REQUIRED)
  set(field_includes)
  foreach(lib CycloneDDS::ddsc nlohmann_json::nlohmann_json)
    get_target_property(dirs ${lib} INTERFACE_INCLUDE_DIRECTORIES)
    if(dirs)
      list(APPEND field_includes ${dirs})
    endif()
  endforeach()
  list(REMOVE_ITEM field_includes ${CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES})  # -isystem /usr/include breaks libstdc++
  list(REMOVE_DUPLICATES field_includes)
  string(REPLACE ";" "\\;" field_includes "${field_includes}")
  add_test(NAME dds_message_fields_break_the_build COMMAND ${GRCONV_SYSTEM_PYTHON3}
    ${CMAKE_CURRENT_SOURCE_DIR}/edge/message_fields_build_test.py --cxx ${CMAKE_CXX_COMPILER} --idlc ${GRCONV_IDLC}
    --source ${PROJECT_SOURCE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/message_fields "--include=${field_includes}")
  set_tests_properties(dds_message_fields_break_the_build PROPERTIES TIMEOUT 300)
endif()
