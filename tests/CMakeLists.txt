# One GoogleTest binary per sub-folder (tests/<area>/*.cpp -> test_<area>). Each area names the libraries its files
# include and the programs its tests start as processes (they are built before it): `--target test_<area>` builds
# what that area needs and no more. tests/common/ is header-only (the helpers link what their users link).
include(GoogleTest)
set(test_libs GTest::gtest_main GTest::gmock nlohmann_json::nlohmann_json)

# grconv_test(<area> [LIBS ...] [PROGRAMS ...] [NEEDS dds|ros1 ...]): test_<area> from tests/<area>/,
# skipped in builds without what NEEDS names.
function(grconv_test area)
  cmake_parse_arguments(ARG "" "" "LIBS;PROGRAMS;NEEDS" ${ARGN})
  foreach(need IN LISTS ARG_NEEDS)
    if((need STREQUAL "dds" AND NOT GRCONV_WITH_DDS) OR (need STREQUAL "ros1" AND NOT TARGET grconv::ros1))
      return()
    endif()
  endforeach()
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  add_executable(test_${area} ${sources})
  target_link_libraries(test_${area} PRIVATE ${ARG_LIBS} ${test_libs})
  if("ros1" IN_LIST ARG_NEEDS)
    set_target_properties(test_${area} PROPERTIES CXX_STANDARD 17)  # roscpp's message headers (drivers/ros1)
  endif()
  if(TARGET grconv::ros1)  # tests/ros1/ros_master.hpp (a roscore for the test) and rostopic's message modules
    target_compile_definitions(test_${area} PRIVATE GRCONV_ROS1_PYTHONPATH="${GRCONV_ROS1_PYTHONPATH}"
      GRCONV_ROS1_MSG_DIR="${PROJECT_SOURCE_DIR}/drivers/ros1/msg")
  endif()
  target_include_directories(test_${area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/firmware-host)
  target_compile_definitions(test_${area} PRIVATE
    GRCONV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GRCONV_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    GRCONV_BIN_DIR="${PROJECT_BINARY_DIR}/firmware-host")
  grconv_warnings(test_${area})
  foreach(program IN LISTS ARG_PROGRAMS)
    if(TARGET ${program})
      add_dependencies(test_${area} ${program})
    endif()
  endforeach()
  gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endfunction()

# area        libraries it includes                                          programs it starts
grconv_test(kernels    LIBS grconv::runtime_core grconv::kernels                    PROGRAMS grconv-bench)
grconv_test(bench      LIBS grconv::bench_peak grconv::runtime_core)
grconv_test(int8       LIBS grconv::tools grconv::quantizer)
grconv_test(format     LIBS grconv::runtime libzip::zip)
grconv_test(model      LIBS grconv::tools)
grconv_test(import     LIBS grconv::tools libzip::zip                                PROGRAMS grconv)
grconv_test(pipeline   LIBS grconv::tools)
grconv_test(synth      LIBS grconv::scenes                                           PROGRAMS grconv)
if(GRCONV_WITH_TRAINING)  # without LibTorch test_train checks that `grconv train` says how to enable it
  grconv_test(train    LIBS grconv::train                                            PROGRAMS grconv)
else()
  grconv_test(train    LIBS grconv::base                                             PROGRAMS grconv)
endif()
grconv_test(calib      LIBS grconv::calib)
grconv_test(can        LIBS grconv::can grconv::calib grconv::dds
                       PROGRAMS grconv-can-drive-sim grconv-controller               NEEDS dds)
grconv_test(edge       LIBS grconv::edge_node grconv::camera_synthetic grconv::tools
                       PROGRAMS grconv grconv-edge grconv-echo grconv-camera-replay  NEEDS dds)
grconv_test(controller LIBS grconv::controller grconv::camera grconv::scenes
                       PROGRAMS grconv grconv-edge grconv-controller grconv-sim-baxter grconv-calibrate-cell NEEDS dds)
grconv_test(faults     LIBS grconv::dds grconv::calib grconv::runtime
                       PROGRAMS grconv-edge grconv-controller grconv-sim-baxter      NEEDS dds)
grconv_test(system     LIBS grconv::dds grconv::calib grconv::scenes
                       PROGRAMS grconv-edge grconv-controller grconv-sim-baxter      NEEDS dds)
grconv_test(ros1       LIBS grconv::ros1 grconv::dds grconv::calib
                       PROGRAMS grconv-edge grconv-controller grconv-sim-baxter grconv-echo grconv-camera-replay
                       NEEDS dds ros1)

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

# The layer table (cmake/LayerTable.cmake): README.md's table says what it says, and the configure step refuses a
# link it does not allow, naming both targets (a fresh configure of this tree with one wrong link added).
add_test(NAME layer_table_matches_readme COMMAND ${GRCONV_SYSTEM_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/check_layer_table.py
  ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_BINARY_DIR}/layers.txt)
add_test(NAME layer_check_refuses_a_wrong_link COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR}
  -B ${PROJECT_BINARY_DIR}/layer_check_wrong_link -G Ninja -DGRCONV_BUILD_BENCH=OFF
  -DGRCONV_EXTRA_LINK=grconv_kernels,grconv::calib)
set_tests_properties(layer_check_refuses_a_wrong_link PROPERTIES TIMEOUT 300
  PASS_REGULAR_EXPRESSION "grconv_kernels \\(row kernels\\) links grconv_calib \\(row calib\\)")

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
add_test(NAME layer_check_keeps_offline_tools_out_of_the_edge COMMAND ${CMAKE_COMMAND} -S ${PROJECT_SOURCE_DIR}
  -B ${PROJECT_BINARY_DIR}/layer_check_edge_tools -G Ninja -DGRCONV_BUILD_BENCH=OFF
  -DGRCONV_EXTRA_LINK=grconv-edge,grconv::scenes)
set_tests_properties(layer_check_keeps_offline_tools_out_of_the_edge PROPERTIES TIMEOUT 300
  PASS_REGULAR_EXPRESSION "grconv-edge links grconv_scenes, which is an offline tool")
