# grconv-sim-baxter: the simulated Baxter on its DDS topics, and with ROS 1 built (ros1_sim.cpp) on its SDK's
# ROS 1 topics.
set(sources ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
set(libs grconv::dds grconv::robot grconv::calib grconv::program_common CLI11::CLI11 nlohmann_json::nlohmann_json)
if(GRCONV_WITH_ROS1)
  list(APPEND sources ${CMAKE_CURRENT_SOURCE_DIR}/ros1_sim.cpp)
  list(APPEND libs grconv::ros1)
endif()
grconv_program(grconv-sim-baxter SOURCES ${sources} LIBS ${libs})
