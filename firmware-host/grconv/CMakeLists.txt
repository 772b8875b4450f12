# grconv: the offline CLI (verbs in cmd_<verb>.cpp self-register, command.hpp). The only program that links the
# offline tools; `grconv train` links LibTorch in builds with GRCONV_WITH_TRAINING.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(libs grconv::tools grconv::calib grconv::bench_command CLI11::CLI11 nlohmann_json::nlohmann_json)
if(GRCONV_WITH_TRAINING)
  list(APPEND libs grconv::train)
endif()
grconv_program(grconv SOURCES ${sources} LIBS ${libs})
