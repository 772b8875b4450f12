# SocketCAN and seqpacket transports, CANopen codec, the CiA 402 master and simulated drives, and CanRobot (the
# arm on those drives behind grconv::robot's interface).
grconv_library(can DEPS grconv::robot grconv::base yaml-cpp Threads::Threads)
