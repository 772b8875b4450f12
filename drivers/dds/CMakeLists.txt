# The Cyclone DDS wrapper, the messages of idl/ (compiled by idlc into grconv_msgs, which the edge and the host
# both link), topic names and QoS, and DdsRobot (the arm on Baxter's DDS topics behind grconv::robot's interface).
file(GLOB idl_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/idl/*.idl)
idlc_generate(TARGET grconv_msgs FILES ${idl_files} WARNINGS no-implicit-extensibility)
grconv_library(dds DEPS grconv::robot grconv::calib grconv::runtime CycloneDDS::ddsc grconv_msgs)
