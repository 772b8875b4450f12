cmake_minimum_required(VERSION 3.25)
project(grconv_edge VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GRCONV_WERROR "Treat warnings as errors" ON)
option(GRCONV_BUILD_TESTS "Build the GoogleTest suites" ${PROJECT_IS_TOP_LEVEL})
option(GRCONV_BUILD_BENCH "Build the Google Benchmark suites" ${PROJECT_IS_TOP_LEVEL})
option(GRCONV_WITH_DDS "Build grconv::dds and what needs it (the edge node, the controller, the simulated arm)" ON)
option(GRCONV_WITH_TRAINING "Build `grconv train` (needs LibTorch)" OFF)
option(GRCONV_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (clang; the asan preset turns it on)" OFF)
option(GRCONV_ISA_AVX2 "Build the AVX2 kernels" ON)
option(GRCONV_ISA_AVX512VNNI "Build the AVX-512 VNNI kernels" ON)
option(GRCONV_ISA_AVXVNNI "Build the AVX-VNNI kernels" ON)
# Cross builds without target libraries (OpenCV, Cyclone DDS for arm64) build the kernels, the standard-library
# parts of the model layer (grconv::runtime_core: the int8 executor and what it needs; grconv::quantizer) and
# their tests only.
option(GRCONV_KERNELS_ONLY "Build only grconv::kernels, the int8 executor and their tests" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

# ccache when present (scripts/setup.sh installs it): a rebuild compiles only what changed. The base directory
# makes the cache key relative to the source tree, so clones and worktrees of the project share hits.
find_program(GRCONV_CCACHE ccache)
if(GRCONV_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} ${GRCONV_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${PROJECT_SOURCE_DIR} ${GRCONV_CCACHE})
endif()
include(GrconvTargets)
include(GrconvLayers)

find_package(Threads REQUIRED)
if(GRCONV_KERNELS_ONLY)
  add_subdirectory(kernels)
  # nlohmann_json is header-only and the same for every target: use the build machine's copy through a folder
  # that holds nothing else (adding /usr/include itself would mix x86-64 system headers into the build).
  find_path(GRCONV_NLOHMANN_DIR nlohmann/json.hpp PATHS /usr/include NO_CMAKE_FIND_ROOT_PATH REQUIRED)
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/host-headers)
  file(CREATE_LINK ${GRCONV_NLOHMANN_DIR}/nlohmann ${CMAKE_BINARY_DIR}/host-headers/nlohmann SYMBOLIC)
  add_library(nlohmann_json::nlohmann_json INTERFACE IMPORTED)
  target_include_directories(nlohmann_json::nlohmann_json SYSTEM INTERFACE ${CMAKE_BINARY_DIR}/host-headers)
  add_subdirectory(model)  # each part's standard-library targets only: base, runtime_core, quantizer
  if(GRCONV_BUILD_TESTS)
    enable_testing()
    find_package(GTest QUIET)
    if(NOT GTest_FOUND)  # cross builds: GoogleTest from Debian's sources, built for the target
      add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)
      if(NOT TARGET GTest::gtest_main)
        add_library(GTest::gtest_main ALIAS gtest_main)
      endif()
      target_compile_options(gtest PRIVATE -Wno-restrict)  # GCC 12 false positive inside gtest.cc
    endif()
    include(GoogleTest)
    file(GLOB kernels_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/kernels/*.cpp)
    set(int8_tests fixed_point_test.cpp int8_ref_test.cpp int8_alloc_test.cpp)  # those without model files
    list(TRANSFORM int8_tests PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/tests/int8/)
    foreach(area kernels int8)
      add_executable(test_${area} ${${area}_tests})
      target_link_libraries(test_${area} PRIVATE grconv::quantizer GTest::gtest_main)
      target_include_directories(test_${area} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
      target_compile_definitions(test_${area} PRIVATE GRCONV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        GRCONV_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared" GRCONV_BIN_DIR="${PROJECT_BINARY_DIR}/firmware-host")
      grconv_warnings(test_${area})
      gtest_discover_tests(test_${area} DISCOVERY_TIMEOUT 300 PROPERTIES TIMEOUT 900)
    endforeach()
  endif()
  return()
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(libzip REQUIRED)
find_package(yaml-cpp REQUIRED)

add_subdirectory(kernels)
add_subdirectory(bench/peak)  # the peak loops: bench/ and `grconv bench` link them, whatever GRCONV_BUILD_BENCH says
add_subdirectory(model)
add_subdirectory(calib)
if(GRCONV_WITH_DDS)
  find_package(CycloneDDS REQUIRED)
endif()
add_subdirectory(drivers)  # grconv::dds only with GRCONV_WITH_DDS
add_subdirectory(firmware-host)
include(packaging/Packaging.cmake)  # install layout + cpack .deb (packaging/build_deb.sh)
if(GRCONV_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(GRCONV_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
if(GRCONV_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
# The layer table and the edge programs' links are checked once every target exists.
# GRCONV_EXTRA_LINK="<target>,<library>" adds one link
# first, to see the check refuse a link the table does not allow (tests/CMakeLists.txt, layer_check_*).
include(LayerTable)
if(GRCONV_EXTRA_LINK)
  string(REPLACE "," ";" extra_link "${GRCONV_EXTRA_LINK}")
  list(GET extra_link 0 extra_target)
  list(GET extra_link 1 extra_library)
  target_link_libraries(${extra_target} PUBLIC ${extra_library})
endif()
grconv_check_layers()
get_property(edge_programs GLOBAL PROPERTY GRCONV_EDGE_PROGRAMS)  # firmware-host/CMakeLists.txt
foreach(program IN LISTS edge_programs)
  if(TARGET ${program})
    grconv_assert_links_none(${program} grconv_tools grconv_scenes grconv_quantizer grconv_train)
  endif()
endforeach()
