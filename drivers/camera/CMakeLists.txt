# Frame sources the edge node ships: Cornell/Jacquard/replay folders and V4L2 cameras; pacing and intrinsics
# look-up. Runtime libraries only: the edge node does not link the offline tools.
grconv_library(camera DEPS grconv::runtime grconv::calib ${OpenCV_LIBS} EXCLUDE "/synthetic/")
# The synthetic scene generator as a live camera, for tests and benchmarks (it links the offline tools).
add_subdirectory(synthetic)
