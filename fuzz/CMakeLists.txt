# libFuzzer targets for every parser of outside input (docs/safety.md), one file per target:
# fuzz/fuzz_<target>.cpp -> executable fuzz_<target>. Built by the asan preset (clang, GRCONV_BUILD_FUZZ=ON),
# whose flags instrument the whole tree with ASan + UBSan and libFuzzer's coverage feedback
# (-fsanitize=fuzzer-no-link), so the same build runs the test suite under the sanitizers and the fuzzers:
#   cmake --preset asan && cmake --build build/asan && scripts/fuzz.sh 10
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "GRCONV_BUILD_FUZZ needs clang (libFuzzer): use the asan preset")
endif()

set(fuzz_libs grconv::tools grconv::calib grconv::robot grconv::can)
if(TARGET grconv::dds)
  list(APPEND fuzz_libs grconv::dds)
endif()
file(GLOB targets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
# The camera and ROS 1 targets link what the edge node's sources and the ros1 robot are made of, not the tools.
# The ROS 1 ones reach roscpp through ros1_wire.cpp, the one C++17 file here (roscpp's headers are not C++20).
set(camera_targets fuzz_ros1_camera fuzz_ros1_baxter fuzz_camera_pairing fuzz_v4l2_frames fuzz_dds_camera)
set(camera_fuzz_libs grconv::camera grconv::calib grconv::robot)
set(ros1_targets fuzz_ros1_camera fuzz_ros1_baxter fuzz_camera_pairing)
if(TARGET grconv::ros1)
  add_library(grconv_fuzz_ros1 STATIC ${CMAKE_CURRENT_SOURCE_DIR}/ros1_wire.cpp)
  set_target_properties(grconv_fuzz_ros1 PROPERTIES CXX_STANDARD 17)
  target_link_libraries(grconv_fuzz_ros1 PUBLIC grconv::ros1)
  target_compile_options(grconv_fuzz_ros1 PRIVATE -Wall -Wextra -Werror)
  list(APPEND camera_fuzz_libs grconv_fuzz_ros1)
else()
  foreach(t IN LISTS ros1_targets)
    list(FILTER targets EXCLUDE REGEX "/${t}\\.cpp$")
  endforeach()
endif()
set(fuzz_targets)
foreach(src IN LISTS targets)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  if(name IN_LIST camera_targets)
    target_link_libraries(${name} PRIVATE ${camera_fuzz_libs})
  else()
    target_link_libraries(${name} PRIVATE ${fuzz_libs})
  endif()
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Werror)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND fuzz_targets ${name})
endforeach()
add_custom_target(fuzz_all DEPENDS ${fuzz_targets})

# Writes the seed corpora (fuzz/corpus/<target>/) from our own serialisers; run by hand when formats change.
add_executable(make_fuzz_corpus EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/make_corpus.cpp)
find_package(GTest REQUIRED)  # tests/import/torch_writer.hpp (the checkpoint writer) includes gtest
target_link_libraries(make_fuzz_corpus PRIVATE ${fuzz_libs} GTest::gtest)
target_compile_definitions(make_fuzz_corpus PRIVATE GRCONV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GRCONV_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
target_include_directories(make_fuzz_corpus PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(make_fuzz_corpus PRIVATE -Wall -Wextra -Werror)

# Writes the seed corpora of the camera and ROS 1 targets from real messages (scenes/ frames cropped to 32x24,
# serialised by roscpp and Cyclone as our publishers send them); run by hand when formats change.
if(TARGET grconv::ros1)
  add_executable(make_camera_corpus EXCLUDE_FROM_ALL ${CMAKE_CURRENT_SOURCE_DIR}/make_camera_corpus.cpp)
  target_link_libraries(make_camera_corpus PRIVATE ${camera_fuzz_libs})
  target_compile_definitions(make_camera_corpus PRIVATE GRCONV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_include_directories(make_camera_corpus PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(make_camera_corpus PRIVATE -Wall -Wextra -Werror)
endif()
