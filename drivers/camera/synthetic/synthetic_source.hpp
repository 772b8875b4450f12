#pragma once
// The synthetic scene generator (model/tools/synth) as a live camera: scene 0, 1, 2, ... of a seed rendered at
// the set rate, with the generator's camera intrinsics. Rendering happens in next(), so a rate above what
// the renderer sustains simply runs as fast as it can.
#include <memory>

#include "drivers/camera/frame_source.hpp"

namespace grconv::camera {

std::unique_ptr<FrameSource> make_synthetic_source(uint64_t seed, const SourceOptions& options);

}  // namespace grconv::camera
