# Frame sources: Cornell/Jacquard/replay files, synthetic scenes, V4L2 cameras; pacing and intrinsics look-up.
grconv_library(camera DEPS grconv::runtime grconv::scenes grconv::calib ${OpenCV_LIBS})
