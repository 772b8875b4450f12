# Intrinsics, hand-eye, frames.
grconv_library(calib DEPS Eigen3::Eigen ${OpenCV_LIBS} nlohmann_json::nlohmann_json yaml-cpp)
