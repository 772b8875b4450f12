# Intrinsics, hand-eye, frames, Baxter kinematics and the pick-and-place task logic (pure C++, no DDS).
# grconv::base for grconv::Error and the scene camera (the demo's default camera pose).
grconv_library(calib DEPS grconv::base Eigen3::Eigen ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
