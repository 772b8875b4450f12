# Camera sources, Cyclone DDS wrapper + IDL, SocketCAN/CANopen, joint-command sinks.
file(GLOB idl_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dds/idl/*.idl)
# grconv::scenes: the cornell:, jacquard: and synthetic camera sources read and render frames with it.
grconv_library(drivers DEPS grconv::runtime grconv::scenes grconv::calib CycloneDDS::ddsc ${OpenCV_LIBS})
if(idl_files)
  idlc_generate(TARGET grconv_msgs FILES ${idl_files} WARNINGS no-implicit-extensibility)
  target_link_libraries(grconv_drivers PUBLIC grconv_msgs)
endif()
