# libFuzzer targets for every parser of outside input (docs/safety.md). A separate CMake project so the
# whole tree is built with clang's fuzzer + ASan + UBSan instrumentation without touching the main build:
#   CC=clang CXX=clang++ cmake -S fuzz -B build/fuzz -G Ninja && cmake --build build/fuzz
# (scripts/fuzz.sh does this and runs every target on its seed corpus in fuzz/corpus/<target>/).
# One file per target: fuzz/fuzz_<target>.cpp -> executable fuzz_<target>.
cmake_minimum_required(VERSION 3.25)
project(grconv_fuzz LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "fuzz/ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

# Instrument the libraries too (coverage feedback + sanitizers inside the parsers), not only the harnesses.
set(sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
string(JOIN " " sanitize_flags ${sanitize})
set(CMAKE_C_FLAGS "${CMAKE_C_FLAGS} -fsanitize=fuzzer-no-link ${sanitize_flags}")
set(CMAKE_CXX_FLAGS "${CMAKE_CXX_FLAGS} -fsanitize=fuzzer-no-link ${sanitize_flags} -Wno-unknown-warning-option")
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -gline-tables-only")
set(GRCONV_BUILD_TESTS OFF CACHE BOOL "" FORCE)
set(GRCONV_BUILD_BENCH OFF CACHE BOOL "" FORCE)
# The SIMD kernels are not parsers and are slow to build instrumented: the scalar paths suffice here.
foreach(isa AVX2 AVXVNNI AVX512VNNI)
  set(GRCONV_ISA_${isa} OFF CACHE BOOL "" FORCE)
endforeach()
set(GRCONV_WERROR OFF CACHE BOOL "clang warns about GCC-only options" FORCE)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/.. grconv EXCLUDE_FROM_ALL)

set(libs grconv::model grconv::calib)
if(TARGET grconv::drivers)
  list(APPEND libs grconv::drivers)
endif()
file(GLOB targets CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src IN LISTS targets)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${libs})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${CMAKE_CURRENT_SOURCE_DIR}/../tests)
  target_compile_options(${name} PRIVATE -Wall -Wextra -Werror)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer ${sanitize})
endforeach()

# Writes the seed corpora (fuzz/corpus/<target>/) from our own serialisers; run by hand when formats change.
add_executable(make_fuzz_corpus ${CMAKE_CURRENT_SOURCE_DIR}/make_corpus.cpp)
find_package(GTest REQUIRED)  # tests/import/torch_writer.hpp (the checkpoint writer) includes gtest
target_link_libraries(make_fuzz_corpus PRIVATE ${libs} GTest::gtest)
target_compile_definitions(make_fuzz_corpus PRIVATE GRCONV_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/.."
  GRCONV_SHARED_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../shared")
target_include_directories(make_fuzz_corpus PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${CMAKE_CURRENT_SOURCE_DIR}/../tests)
target_compile_options(make_fuzz_corpus PRIVATE -Wall -Wextra -Werror)
target_link_options(make_fuzz_corpus PRIVATE ${sanitize})
