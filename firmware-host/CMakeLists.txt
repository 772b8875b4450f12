# One executable per sub-folder: grconv, grconv-edge, grconv-controller, grconv-sim-baxter, grconv-echo, ...
# Each folder's CMakeLists.txt builds its program with grconv_program() and names the libraries it links (those its
# files include, no more). A folder with a NEEDS_DDS file is skipped when GRCONV_WITH_DDS is off. common/ is no
# program: it is the code they all share (grconv::program_common, e.g. how SIGINT/SIGTERM stop them).
add_subdirectory(common)
file(GLOB program_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(REMOVE_ITEM program_dirs ${CMAKE_CURRENT_SOURCE_DIR}/common)

# Two packages (packaging/Packaging.cmake): grconv-edge, what runs on the board next to the camera, and
# grconv-tools, the offline CLI, the host controller and the simulators. The edge programs link the runtime
# only: a check at the end of the configure step fails when one of them reaches an offline tool.
set(GRCONV_EDGE_PROGRAMS grconv-edge grconv-bench grconv-echo)

# grconv_program(<name> SOURCES ... [LIBS ...]): the executable, its warnings and its install rule (into the
# edge or the tools package). Every program lands in this folder's build directory (tests run them from there),
# wherever it is defined.
set(GRCONV_PROGRAM_DIR ${CMAKE_CURRENT_BINARY_DIR})
function(grconv_program program)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${program} ${ARG_SOURCES})
  set_target_properties(${program} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${GRCONV_PROGRAM_DIR})
  target_link_libraries(${program} PRIVATE ${ARG_LIBS})
  target_include_directories(${program} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  grconv_warnings(${program})
  if(program IN_LIST GRCONV_EDGE_PROGRAMS)
    install(TARGETS ${program} RUNTIME DESTINATION bin COMPONENT edge)
  else()
    install(TARGETS ${program} RUNTIME DESTINATION bin COMPONENT tools)
  endif()
endfunction()

foreach(dir IN LISTS program_dirs)
  if(NOT IS_DIRECTORY ${dir} OR (NOT GRCONV_WITH_DDS AND EXISTS ${dir}/NEEDS_DDS))
    continue()
  endif()
  get_filename_component(program ${dir} NAME)
  add_subdirectory(${dir} ${CMAKE_CURRENT_BINARY_DIR}/${program}.dir)  # (its own build folder: the program itself
endforeach()                                                           #  is ${program} here)
# The programs of the packages this build makes (a cross build packages the edge only): packaging/build_deb.sh
# builds these.
set(packaged_programs "")
foreach(dir IN LISTS program_dirs)
  get_filename_component(program ${dir} NAME)
  if(TARGET ${program} AND (NOT CMAKE_CROSSCOMPILING OR program IN_LIST GRCONV_EDGE_PROGRAMS))
    list(APPEND packaged_programs ${program})
  endif()
endforeach()
list(JOIN packaged_programs "\n" packaged_programs)
file(WRITE ${PROJECT_BINARY_DIR}/packaging/programs.txt "${packaged_programs}\n")
# The top-level CMakeLists.txt checks, once every target exists, that none of these reaches an offline tool.
set_property(GLOBAL PROPERTY GRCONV_EDGE_PROGRAMS ${GRCONV_EDGE_PROGRAMS})
