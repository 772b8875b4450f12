# The Cyclone DDS wrapper, the messages of idl/ (compiled by idlc into grconv_msgs, which the edge and the host
# both link), topic names and QoS. A transport only: the arm on these topics is drivers/robot/dds, the camera
# topics drivers/camera/ros2, the grasps as the planner's input the controller's (firmware-host/grconv-controller).
file(GLOB idl_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/idl/*.idl)
idlc_generate(TARGET grconv_msgs FILES ${idl_files} WARNINGS no-implicit-extensibility)
grconv_library(dds DEPS grconv::base CycloneDDS::ddsc grconv_msgs)
