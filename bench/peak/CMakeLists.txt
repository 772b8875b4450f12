# The peak-throughput loops, the yardstick of the benchmarks and of `grconv bench` ("% of peak"): a library of
# their own, outside the shipped kernel library. One file per ISA, flags by suffix (cmake/GrconvTargets.cmake).
grconv_library(bench_peak DEPS grconv::kernels)
