# grconv-calibrate-cell: drives the arm through calibration stations (the controller's arms, grconv::controller's
# make_robot), reads the board from a live camera (the edge node's sources, grconv::camera) and writes the hand-eye
# file. A program of its own beside grconv-controller: the controller keeps one job (pick-and-place from grasps) and
# no camera; both share the arm construction and the safety rules (calib/cell follows calib/task's).
grconv_program(grconv-calibrate-cell SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/station_camera.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cell_run.cpp
  LIBS grconv::controller grconv::camera grconv::camera_ros2 grconv::program_common CLI11::CLI11 nlohmann_json::nlohmann_json)
