# The model layer, three products (dependencies point down only):
#   base/    grconv::base     Error, Tensor, data paths, the scene camera file: what every layer needs
#   runtime/ grconv::runtime  what the edge node runs: graph, model files, int8 executor, preprocess, decode
#   tools/   grconv::tools    offline: import, quantizer, datasets, metric, synthetic scenes; train/ (LibTorch)
# The kernels-only cross build (GRCONV_KERNELS_ONLY) takes each one's standard-library part only.
add_subdirectory(base)
add_subdirectory(runtime)
add_subdirectory(tools)
