# The host controller: grasps over DDS → pick-and-place on an arm behind grconv::robot's interface. Its parts
# (make_robot, the choice of arm; the control loop's grasp input and the received grasps as the planner's
# CameraGrasp (camera_grasps.*); the trajectory plot) are the library
# grconv::controller, which the tests link; main.cpp is the program: set-up, the loop, the summary.
# Headers: "grconv-controller/<file>.hpp".
file(GLOB controller_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM controller_sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(grconv_controller STATIC ${controller_sources})
add_library(grconv::controller ALIAS grconv_controller)
target_include_directories(grconv_controller PUBLIC ${PROJECT_SOURCE_DIR}/firmware-host)
# One arm per transport: a new one is a link here and a line in make_robot.cpp.
target_link_libraries(grconv_controller PUBLIC grconv::dds grconv::robot_dds grconv::can grconv::robot grconv::calib
  ${OpenCV_LIBS})
if(TARGET grconv::ros1)  # a real Baxter through its SDK's ROS 1 topics (--joint-sink ros1)
  target_link_libraries(grconv_controller PUBLIC grconv::ros1)
endif()
grconv_warnings(grconv_controller)
grconv_program(grconv-controller SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp
  LIBS grconv::controller grconv::program_common CLI11::CLI11 nlohmann_json::nlohmann_json)
# --ros1-publish: /tf_static and the selected grasp over ROS 1, in builds with ROS 1 only.
if(TARGET grconv::ros1_visuals)
  target_link_libraries(grconv-controller PRIVATE grconv::ros1_visuals)
endif()
