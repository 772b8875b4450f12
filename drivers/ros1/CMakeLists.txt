# grconv::ros1: a real Baxter through its SDK's ROS 1 topics (roscpp from Debian, no catkin), and the
# baxter_core_msgs messages it speaks. The .msg files in msg/ are the robot's interface; their C++ headers
# (and Python modules, so that Debian's rostopic can decode our topics) are generated here with Debian's
# gencpp and genpy. None of these messages uses another package's types, so the generators need no -I
# beyond this package's own folder.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ROS1 REQUIRED IMPORTED_TARGET roscpp std_msgs sensor_msgs)
find_program(GRCONV_ROS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)  # Debian's, with genmsg
set(gencpp_script /usr/lib/gencpp/gen_cpp.py)
set(gencpp_templates /usr/share/gencpp)
set(genpy_script /usr/lib/genpy/genmsg_py.py)
foreach(f ${gencpp_script} ${gencpp_templates}/msg.h.template ${genpy_script})
  if(NOT EXISTS ${f})
    message(FATAL_ERROR "${f} is missing: install python3-gencpp and python3-genpy (scripts/setup.sh)")
  endif()
endforeach()

set(msg_dir ${CMAKE_CURRENT_SOURCE_DIR}/msg)
set(msg_names JointCommand EndEffectorCommand EndEffectorState AssemblyState)
set(cpp_out ${CMAKE_CURRENT_BINARY_DIR}/include/baxter_core_msgs)
set(py_out ${CMAKE_CURRENT_BINARY_DIR}/python/baxter_core_msgs/msg)
set(headers)
set(py_modules)
foreach(m IN LISTS msg_names)
  add_custom_command(
    OUTPUT ${cpp_out}/${m}.h
    COMMAND ${GRCONV_ROS_PYTHON} ${gencpp_script} ${msg_dir}/${m}.msg -Ibaxter_core_msgs:${msg_dir}
            -p baxter_core_msgs -o ${cpp_out} -e ${gencpp_templates}
    DEPENDS ${msg_dir}/${m}.msg ${gencpp_templates}/msg.h.template
    COMMENT "gencpp baxter_core_msgs/${m}" VERBATIM)
  add_custom_command(
    OUTPUT ${py_out}/_${m}.py
    COMMAND ${GRCONV_ROS_PYTHON} ${genpy_script} ${msg_dir}/${m}.msg -Ibaxter_core_msgs:${msg_dir}
            -p baxter_core_msgs -o ${py_out}
    DEPENDS ${msg_dir}/${m}.msg
    COMMENT "genpy baxter_core_msgs/${m}" VERBATIM)
  list(APPEND headers ${cpp_out}/${m}.h)
  list(APPEND py_modules ${py_out}/_${m}.py)
endforeach()
add_custom_command(
  OUTPUT ${py_out}/__init__.py ${CMAKE_CURRENT_BINARY_DIR}/python/baxter_core_msgs/__init__.py
  COMMAND ${GRCONV_ROS_PYTHON} ${genpy_script} --initpy -p baxter_core_msgs -o ${py_out}
  COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_CURRENT_BINARY_DIR}/python/baxter_core_msgs/__init__.py
  DEPENDS ${py_modules}
  COMMENT "genpy baxter_core_msgs/__init__" VERBATIM)
add_custom_target(grconv_baxter_core_msgs DEPENDS ${headers} ${py_out}/__init__.py)
# Where the Python modules are (tests and the demo put it on PYTHONPATH for rostopic).
set(GRCONV_ROS1_PYTHONPATH ${CMAKE_CURRENT_BINARY_DIR}/python CACHE INTERNAL "")

file(GLOB ros1_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(grconv_ros1 STATIC ${ros1_sources})
add_library(grconv::ros1 ALIAS grconv_ros1)
add_dependencies(grconv_ros1 grconv_baxter_core_msgs)
# roscpp's message headers do not compile as C++20 (they rebind std::allocator<void>, removed in C++20), so
# every file that includes them is C++17, and no header of ours that others include names a ROS type.
set_target_properties(grconv_ros1 PROPERTIES CXX_STANDARD 17)
target_include_directories(grconv_ros1 PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
# roscpp's and the generated headers are not ours to keep warning-free.
target_include_directories(grconv_ros1 SYSTEM PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>)
# The image subscriber (ros1_image_topics.*) hands the ros1:NS camera source (drivers/camera/ros1) plain views.
target_link_libraries(grconv_ros1 PUBLIC grconv::robot grconv::calib grconv::camera_views PkgConfig::ROS1 Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(grconv_ros1 PUBLIC GRCONV_WITH_ROS1=1)
grconv_warnings(grconv_ros1)

# What RViz reads over ROS 1 (grconv-edge and grconv-controller --ros1-publish): needs the DDS IDL's C structs too.
if(TARGET grconv_msgs)
  add_subdirectory(visuals)
endif()
