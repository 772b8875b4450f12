# SocketCAN and seqpacket transports, CANopen codec, the CiA 402 master and simulated drives, and CanRobot (the
# arm on those drives behind grconv::robot's interface). yaml-cpp reads the bus configuration (bus_config.cpp).
grconv_library(can DEPS grconv::robot grconv::base Threads::Threads PRIVATE_DEPS yaml-cpp)
