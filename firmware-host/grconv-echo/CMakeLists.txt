# grconv-echo: prints the grasp arrays of a topic as JSON.
grconv_program(grconv-echo SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp
  LIBS grconv::dds grconv::program_common CLI11::CLI11 nlohmann_json::nlohmann_json)
