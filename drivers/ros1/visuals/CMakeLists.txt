# grconv::ros1_visuals: what RViz and rqt read, over ROS 1 (grconv-edge and grconv-controller --ros1-publish):
# the grasp arrays as ros1/grconv_msgs, the overlay image, the markers, /tf_static and the selected grasp, with
# Debian's standard message headers (visualization_msgs, geometry_msgs, tf2_msgs, sensor_msgs). It converts the
# DDS C structs the ROS 2 side already fills, so it needs the IDL's generated headers (grconv_msgs): built only
# with both DDS and ROS 1. The ros1/grconv_msgs headers and Python modules are generated here with Debian's
# gencpp and genpy; std_msgs/Header.msg, which genmsg needs for their md5, is written from Debian's own
# std_msgs Python module (the package ships no .msg files).
foreach(h visualization_msgs/MarkerArray.h geometry_msgs/PoseStamped.h tf2_msgs/TFMessage.h sensor_msgs/Image.h)
  if(NOT EXISTS /usr/include/${h})
    message(FATAL_ERROR "/usr/include/${h} is missing: install libvisualization-msgs-dev libgeometry-msgs-dev "
                        "libtf2-msgs-dev libsensor-msgs-dev (scripts/setup.sh)")
  endif()
endforeach()

set(std_dir ${CMAKE_CURRENT_BINARY_DIR}/ros1_std_msgs/std_msgs/msg)
add_custom_command(
  OUTPUT ${std_dir}/Header.msg
  COMMAND ${CMAKE_COMMAND} -E make_directory ${std_dir}
  COMMAND ${GRCONV_ROS_PYTHON} -c "import sys, std_msgs.msg as m; open(sys.argv[1], 'w').write(m.Header._full_text)"
          ${std_dir}/Header.msg
  COMMENT "std_msgs/Header.msg from Debian's python3-std-msgs" VERBATIM)

set(msg_dir ${PROJECT_SOURCE_DIR}/ros1/grconv_msgs/msg)
file(GLOB grconv_ros1_msgs CONFIGURE_DEPENDS ${msg_dir}/*.msg)
set(cpp_out ${CMAKE_CURRENT_BINARY_DIR}/include/grconv_msgs)
set(py_out ${CMAKE_CURRENT_BINARY_DIR}/python/grconv_msgs/msg)
set(headers)
set(py_modules)
foreach(msg IN LISTS grconv_ros1_msgs)
  get_filename_component(m ${msg} NAME_WE)
  add_custom_command(
    OUTPUT ${cpp_out}/${m}.h
    COMMAND ${GRCONV_ROS_PYTHON} ${gencpp_script} ${msg} -Igrconv_msgs:${msg_dir} -Istd_msgs:${std_dir}
            -p grconv_msgs -o ${cpp_out} -e ${gencpp_templates}
    DEPENDS ${msg} ${grconv_ros1_msgs} ${std_dir}/Header.msg ${gencpp_templates}/msg.h.template
    COMMENT "gencpp grconv_msgs/${m} (ROS 1)" VERBATIM)
  add_custom_command(
    OUTPUT ${py_out}/_${m}.py
    COMMAND ${GRCONV_ROS_PYTHON} ${genpy_script} ${msg} -Igrconv_msgs:${msg_dir} -Istd_msgs:${std_dir}
            -p grconv_msgs -o ${py_out}
    DEPENDS ${msg} ${grconv_ros1_msgs} ${std_dir}/Header.msg
    COMMENT "genpy grconv_msgs/${m} (ROS 1)" VERBATIM)
  list(APPEND headers ${cpp_out}/${m}.h)
  list(APPEND py_modules ${py_out}/_${m}.py)
endforeach()
add_custom_command(
  OUTPUT ${py_out}/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/python/grconv_msgs/__init__.py
  COMMAND ${GRCONV_ROS_PYTHON} ${genpy_script} --initpy -p grconv_msgs -o ${py_out}
  COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_CURRENT_BINARY_DIR}/python/grconv_msgs/__init__.py
  DEPENDS ${py_modules}
  COMMENT "genpy grconv_msgs/__init__ (ROS 1)" VERBATIM)
add_custom_target(grconv_ros1_grconv_msgs DEPENDS ${headers} ${py_out}/__init__.py)
set(GRCONV_ROS1_VISUALS_PYTHONPATH ${CMAKE_CURRENT_BINARY_DIR}/python CACHE INTERNAL "")

file(GLOB visuals_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(grconv_ros1_visuals STATIC ${visuals_sources})
add_library(grconv::ros1_visuals ALIAS grconv_ros1_visuals)
add_dependencies(grconv_ros1_visuals grconv_ros1_grconv_msgs)
set_target_properties(grconv_ros1_visuals PROPERTIES CXX_STANDARD 17)  # roscpp's headers (drivers/ros1)
target_include_directories(grconv_ros1_visuals SYSTEM PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(grconv_ros1_visuals PUBLIC grconv::ros1 grconv_msgs)
target_compile_definitions(grconv_ros1_visuals PUBLIC GRCONV_ROS1_VISUALS=1)
grconv_warnings(grconv_ros1_visuals)
