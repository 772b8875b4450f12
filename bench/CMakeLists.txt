# Google Benchmark suites: one binary per bench/*.cpp file (bench_<name>).
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS bench_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE grconv::model benchmark::benchmark)
  if(GRCONV_WITH_DDS)
    target_link_libraries(bench_${name} PRIVATE grconv::drivers)
  endif()
  target_compile_definitions(bench_${name} PRIVATE GRCONV_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    GRCONV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GRCONV_BIN_DIR="${PROJECT_BINARY_DIR}/firmware-host")
  grconv_isa_flags(${src})
endforeach()
