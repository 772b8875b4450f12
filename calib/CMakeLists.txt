# Intrinsics, hand-eye, frames, Baxter kinematics and the pick-and-place task logic (pure C++, no DDS).
# grconv::model for grconv::Error and the synthetic scene camera (the demo's default camera pose).
grconv_library(calib DEPS grconv::model Eigen3::Eigen ${OpenCV_LIBS} nlohmann_json::nlohmann_json yaml-cpp)
