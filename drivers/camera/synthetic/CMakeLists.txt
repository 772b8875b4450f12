# grconv::camera_synthetic: the scene generator (grconv::scenes, offline tools) behind the FrameSource interface.
# Tests and benchmarks use it as a camera without files; the edge node does not link it (replay the scenes of
# `grconv synth --out DIR` with --source cornell:DIR instead).
grconv_library(camera_synthetic DEPS grconv::camera grconv::scenes)
