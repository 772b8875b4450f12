# Google Benchmark suites: one binary per bench/*.cpp file (bench_<name>).
# XNNPACK (Debian libxnnpack-dev + libpthreadpool-dev) is the QS8 convolution peer of bench_kernels; it is
# optional: without it bench_kernels times our kernels only.
find_path(GRCONV_XNNPACK_INCLUDE_DIR xnnpack.h)
find_path(GRCONV_PTHREADPOOL_INCLUDE_DIR pthreadpool.h)
find_library(GRCONV_XNNPACK_LIBRARY XNNPACK)
find_library(GRCONV_PTHREADPOOL_LIBRARY pthreadpool)
if(GRCONV_XNNPACK_INCLUDE_DIR AND GRCONV_PTHREADPOOL_INCLUDE_DIR AND GRCONV_XNNPACK_LIBRARY AND GRCONV_PTHREADPOOL_LIBRARY)
  set(GRCONV_HAVE_XNNPACK ON)
  message(STATUS "bench: XNNPACK peer enabled (${GRCONV_XNNPACK_LIBRARY})")
else()
  set(GRCONV_HAVE_XNNPACK OFF)
  message(STATUS "bench: XNNPACK not found (libxnnpack-dev, libpthreadpool-dev): bench_kernels runs without its peer")
endif()

file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS bench_sources)
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE grconv::tools grconv::bench_peak benchmark::benchmark)
  if(GRCONV_WITH_DDS)
    target_link_libraries(bench_${name} PRIVATE grconv::edge_node)
  endif()
  target_compile_definitions(bench_${name} PRIVATE GRCONV_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    GRCONV_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GRCONV_BIN_DIR="${PROJECT_BINARY_DIR}/firmware-host")
  grconv_isa_flags(${src})
endforeach()

if(GRCONV_HAVE_XNNPACK AND TARGET bench_kernels)
  target_include_directories(bench_kernels SYSTEM PRIVATE ${GRCONV_XNNPACK_INCLUDE_DIR} ${GRCONV_PTHREADPOOL_INCLUDE_DIR})
  target_link_libraries(bench_kernels PRIVATE ${GRCONV_XNNPACK_LIBRARY} ${GRCONV_PTHREADPOOL_LIBRARY})
  target_compile_definitions(bench_kernels PRIVATE GRCONV_HAVE_XNNPACK=1)
endif()
