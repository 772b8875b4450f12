// grconv infer: one frame through the network; writes the four raw maps (and the decoded grasps).
#include <filesystem>

#include "grconv/command.hpp"
#include "model/core/error.hpp"
#include "model/io/npy.hpp"
#include "model/runtime/network.hpp"
#include "model/runtime/paths.hpp"

namespace grconv::cli {
namespace {

struct InferArgs {
  std::string model, input, out, isa = "auto";
  int threads = 1;
};

Tensor load_input(const std::string& path) {
  if (path.ends_with(".npz")) {
    auto arrays = read_npz(path);
    auto it = arrays.find("x");
    if (it == arrays.end()) throw Error(path + ": .npz has no member 'x'");
    return it->second.to_float();
  }
  NpyArray a = read_npy(path);
  if (a.dtype != NpyDtype::f32) throw Error(path + ": input must be float32");
  return a.to_float();
}

void run_infer(const InferArgs& args) {
  const std::string model_path = args.model.empty() ? default_model_path() : args.model;
  auto network = load_network(model_path, {args.isa, args.threads});
  const Tensor input = load_input(args.input);
  NetworkOutputs out;
  network->run(input, out);
  std::filesystem::create_directories(args.out);
  write_npy(args.out + "/pos.npy", out.pos);
  write_npy(args.out + "/cos.npy", out.cos);
  write_npy(args.out + "/sin.npy", out.sin);
  write_npy(args.out + "/width.npy", out.width);
}

void add_infer(CLI::App& root) {
  auto args = std::make_shared<InferArgs>();
  auto* cmd = root.add_subcommand("infer", "Run the network on one frame and write pos/cos/sin/width .npy");
  cmd->add_option("--model", args->model, "Model file (default: the bundled default model)");
  cmd->add_option("--input", args->input, "Network input .npy [n,H,W] / [1,n,H,W], or .npz with 'x'")->required();
  cmd->add_option("--out", args->out, "Output folder")->required();
  cmd->add_option("--isa", args->isa, "Kernel ISA for int8 models (auto, scalar, avx2, avxvnni, avx512vnni)");
  cmd->add_option("--threads", args->threads, "Worker threads")->check(CLI::Range(1, 64));
  cmd->callback([args] { run_infer(*args); });
}

}  // namespace
GRCONV_REGISTER_COMMAND(add_infer);
}  // namespace grconv::cli
