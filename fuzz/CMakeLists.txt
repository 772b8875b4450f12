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
set(fuzz_targets)
foreach(src IN LISTS targets)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${fuzz_libs})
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
