# The benchmark program of the edge package; its command (bench_command.*) is also the CLI's `grconv bench`.
add_library(grconv_bench_command STATIC ${CMAKE_CURRENT_SOURCE_DIR}/bench_command.cpp)
add_library(grconv::bench_command ALIAS grconv_bench_command)
target_include_directories(grconv_bench_command PUBLIC ${PROJECT_SOURCE_DIR}/firmware-host)
target_link_libraries(grconv_bench_command PUBLIC grconv::runtime grconv::bench_peak CLI11::CLI11
                      PRIVATE nlohmann_json::nlohmann_json)
grconv_warnings(grconv_bench_command)
grconv_program(grconv-bench SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp LIBS grconv::bench_command)
