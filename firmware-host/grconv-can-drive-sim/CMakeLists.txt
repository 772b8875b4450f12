# grconv-can-drive-sim: simulated CiA 402 drives on a SocketCAN interface or a seqpacket socket.
grconv_program(grconv-can-drive-sim SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp
  LIBS grconv::can grconv::program_common CLI11::CLI11 nlohmann_json::nlohmann_json)
