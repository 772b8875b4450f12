// grconv synth: synthetic RGB-D tabletop scenes with ground-truth grasps, in the Cornell layout.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "grconv/command.hpp"
#include "model/base/error.hpp"
#include "model/tools/synth/scene_generator.hpp"

namespace grconv::cli {
namespace {

struct SynthArgs {
  uint64_t seed = 1;
  int count = 0, first = 0;
  std::string out;
  synth::SceneConfig config;
  bool clean = false;
  std::string setup = "default", depth;
};

// --setup cornell starts from Cornell's camera and board; explicit camera options then override it.
void apply_setup(SynthArgs& args, const CLI::App& cmd) {
  if (args.setup == "cornell") {
    synth::SceneConfig cornell = synth::cornell_scene_config();
    const auto given = [&](const char* name) { return cmd.count(name) > 0; };
    cornell.min_objects = args.config.min_objects;
    cornell.max_objects = args.config.max_objects;
    if (given("--camera-height")) cornell.camera.pose.height_m = args.config.camera.pose.height_m;
    if (given("--tilt")) cornell.camera.pose.tilt_deg = args.config.camera.pose.tilt_deg;
    if (given("--yaw")) cornell.camera.pose.yaw_deg = args.config.camera.pose.yaw_deg;
    if (given("--roll")) cornell.camera.pose.roll_deg = args.config.camera.pose.roll_deg;
    if (given("--fx")) cornell.camera.fx = args.config.camera.fx;
    if (given("--fy")) cornell.camera.fy = args.config.camera.fy;
    args.config = cornell;
  }
  if (args.depth == "range") args.config.camera.depth_kind = synth::DepthKind::range;
  if (args.depth == "z") args.config.camera.depth_kind = synth::DepthKind::camera_z;
}

void run_synth(SynthArgs& args) {
  if (args.clean) {
    args.config.depth_noise = false;
    args.config.missing_depth = false;
  }
  const synth::SceneGenerator generator(args.seed, args.config);
  std::filesystem::create_directories(args.out);
  synth::write_scene_camera((std::filesystem::path(args.out) / "camera.json").string(), args.config.camera);
  const bool bar = isatty(STDERR_FILENO);
  size_t grasps = 0;
  RgbdFrame frame;
  std::vector<synth::SceneGrasp> scene_grasps;
  for (int i = 0; i < args.count; ++i) {
    const int index = args.first + i;
    generator.render(index, frame, &scene_grasps);
    synth::write_cornell_scene(args.out, index, frame.rgb, frame.depth, scene_grasps);
    grasps += scene_grasps.size();
    if (bar) std::fprintf(stderr, "\rsynth %d/%d scenes", i + 1, args.count);
  }
  if (bar) std::fprintf(stderr, "\n");
  std::fprintf(stderr, "synth: wrote %d scenes (%zu grasp rectangles) and camera.json to %s (seed %llu)\n", args.count,
               grasps, args.out.c_str(), static_cast<unsigned long long>(args.seed));
}

void add_synth(CLI::App& root) {
  auto args = std::make_shared<SynthArgs>();
  auto* cmd = root.add_subcommand("synth", "Render synthetic RGB-D scenes with grasp rectangles (Cornell layout)");
  cmd->add_option("--seed", args->seed, "Random seed (the same seed gives the same scenes)")->required();
  cmd->add_option("--count", args->count, "Number of scenes")->required()->check(CLI::Range(1, 1000000));
  cmd->add_option("--out", args->out, "Output folder (pcdNNNNr.png, pcdNNNNd.tiff, pcdNNNNcpos.txt, camera.json)")
      ->required();
  cmd->add_option("--first", args->first, "Index of the first scene (file number NNNN)")
      ->check(CLI::Range(0, 100000000));
  cmd->add_option("--min-objects", args->config.min_objects, "Fewest objects per scene")->check(CLI::Range(1, 8));
  cmd->add_option("--max-objects", args->config.max_objects, "Most objects per scene")->check(CLI::Range(1, 8));
  cmd->add_option("--camera-height", args->config.camera.pose.height_m, "Camera height above the table (m)");
  cmd->add_option("--tilt", args->config.camera.pose.tilt_deg, "Camera tilt from vertical (degrees)");
  cmd->add_option("--yaw", args->config.camera.pose.yaw_deg, "Camera yaw about the table normal (degrees)");
  cmd->add_option("--roll", args->config.camera.pose.roll_deg, "Camera roll about its optical axis (degrees)");
  cmd->add_option("--fx", args->config.camera.fx, "Focal length x (px)");
  cmd->add_option("--fy", args->config.camera.fy, "Focal length y (px)");
  cmd->add_option("--setup", args->setup,
                  "default: a camera 0.7 m above a table; cornell: Cornell's oblique Kinect (0.66 m, 55° tilt, "
                  "f 575, range depth) over a board on the floor with a backdrop")
      ->check(CLI::IsMember({"default", "cornell"}));
  cmd->add_option("--depth", args->depth, "What depth images hold: z (camera z) or range (distance, as Cornell)")
      ->check(CLI::IsMember({"z", "range"}));
  cmd->add_flag("--clean", args->clean, "No depth noise and no missing depth pixels");
  cmd->callback([args, cmd] {
    apply_setup(*args, *cmd);
    run_synth(*args);
  });
}

}  // namespace
GRCONV_REGISTER_COMMAND(add_synth);
}  // namespace grconv::cli
