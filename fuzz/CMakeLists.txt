# libFuzzer targets for every parser of outside input (docs/safety.md), one file per target:
# fuzz/fuzz_<target>.cpp -> executable fuzz_<target>. Built by the asan preset (clang, GRCONV_BUILD_FUZZ=ON),
# whose flags instrument the whole tree with ASan + UBSan and libFuzzer's coverage feedback
# (-fsanitize=fuzzer-no-link), so the same build runs the test suite under the sanitizers and the fuzzers:
#   cmake --preset asan && cmake --build build/asan && scripts/fuzz.sh 10
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GRCONV_BUILD_FUZZ needs clang (libFuzzer): use the asan preset")
endif()

# The ROS 1 targets reach roscpp through ros1_wire.cpp, the one C++17 file here (roscpp's headers are not C++20).
if(TARGET grconv::ros1)
  add_library(fuzz_ros1_wire STATIC ${CMAKE_CURRENT_SOURCE_DIR}/ros1_wire.cpp)
  set_target_properties(fuzz_ros1_wire PROPERTIES CXX_STANDARD 17)
  target_link_libraries(fuzz_ros1_wire PUBLIC grconv::ros1)
  target_compile_options(fuzz_ros1_wire PRIVATE -Wall -Wextra -Werror)
endif()

# grconv_fuzz(<target> LIBS ... [NEEDS dds|ros1]): fuzz_<target> from fuzz/fuzz_<target>.cpp, linking what it
# includes (a new fuzz_*.cpp gets its line in the table below).
set(fuzz_targets)
function(grconv_fuzz name)
  cmake_parse_arguments(ARG "" "" "LIBS;NEEDS" ${ARGN})
  if(("dds" IN_LIST ARG_NEEDS AND NOT TARGET grconv::dds) OR ("ros1" IN_LIST ARG_NEEDS AND NOT TARGET grconv::ros1))
    return()
  endif()
  add_executable(fuzz_${name} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS})
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(fuzz_${name} PRIVATE -Wall -Wextra -Werror)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set(fuzz_targets ${fuzz_targets} fuzz_${name} PARENT_SCOPE)
endfunction()

# target             libraries it includes
grconv_fuzz(model_file        LIBS grconv::runtime)
grconv_fuzz(int8_model_file   LIBS grconv::runtime)
grconv_fuzz(npy               LIBS grconv::runtime)
grconv_fuzz(npz               LIBS grconv::runtime)
grconv_fuzz(cornell_grasps    LIBS grconv::runtime)
grconv_fuzz(cornell_pcd       LIBS grconv::runtime)
grconv_fuzz(jacquard_grasps   LIBS grconv::runtime)
grconv_fuzz(scene_camera      LIBS grconv::base)
grconv_fuzz(pickle            LIBS grconv::tools)
grconv_fuzz(torch_checkpoint  LIBS grconv::tools)
grconv_fuzz(calib_files       LIBS grconv::calib)
grconv_fuzz(pick_place_config LIBS grconv::calib)
grconv_fuzz(can_bus_config    LIBS grconv::can)
grconv_fuzz(can_frames        LIBS grconv::can)
grconv_fuzz(v4l2_frames       LIBS grconv::camera)
grconv_fuzz(dds_samples       LIBS grconv::controller                       NEEDS dds)
grconv_fuzz(dds_wire          LIBS grconv::controller                       NEEDS dds)
grconv_fuzz(dds_camera        LIBS grconv::camera_ros2                      NEEDS dds)
grconv_fuzz(ros1_camera       LIBS grconv::camera fuzz_ros1_wire          NEEDS ros1)
grconv_fuzz(camera_pairing    LIBS grconv::camera fuzz_ros1_wire          NEEDS ros1)
grconv_fuzz(ros1_baxter       LIBS grconv::camera grconv::calib fuzz_ros1_wire NEEDS ros1)
add_custom_target(fuzz_all DEPENDS ${fuzz_targets})

# Writes the seed corpora (fuzz/corpus/<target>/) from our own serialisers; run by hand when formats change.
add_executable(make_fuzz_corpus EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/make_corpus.cpp)
find_package(GTest REQUIRED)  # tests/import/torch_writer.hpp (the checkpoint writer) includes gtest
target_link_libraries(make_fuzz_corpus PRIVATE grconv::tools grconv::calib grconv::can GTest::gtest
  $<TARGET_NAME_IF_EXISTS:grconv::dds>)
target_compile_definitions(make_fuzz_corpus PRIVATE GRCONV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GRCONV_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
target_include_directories(make_fuzz_corpus PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/firmware-host)
target_compile_options(make_fuzz_corpus PRIVATE -Wall -Wextra -Werror)

# Writes the seed corpora of the camera and ROS 1 targets from real messages (scenes/ frames cropped to 32x24,
# serialised by roscpp and Cyclone as our publishers send them); run by hand when formats change.
if(TARGET grconv::ros1)
  add_executable(make_camera_corpus EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/make_camera_corpus.cpp)
  target_link_libraries(make_camera_corpus PRIVATE grconv::camera_ros2 grconv::calib fuzz_ros1_wire)
  target_compile_definitions(make_camera_corpus PRIVATE GRCONV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(make_camera_corpus PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(make_camera_corpus PRIVATE -Wall -Wextra -Werror)
endif()
