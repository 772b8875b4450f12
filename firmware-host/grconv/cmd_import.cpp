// grconv import: PyTorch checkpoint (legacy full-module pickle or zip state_dict) → grconv model file.
#include <cstdio>

#include "grconv/command.hpp"
#include "model/runtime/format/model_file.hpp"
#include "model/tools/import/import_checkpoint.hpp"

namespace grconv::cli {
namespace {

struct ImportArgs {
  std::string from, out;
};

void run_import(const ImportArgs& args) {
  const ImportedCheckpoint imported = import_pytorch_checkpoint(args.from);
  write_model_file(args.out, imported_model_file(imported));
  const auto& info = imported.metadata["import"];
  std::fprintf(stderr, "grconv import: %s (%s, %s) -> %s: GR-ConvNet3 C=%d n=%d, %zu tensors, %lld parameters\n",
               args.from.c_str(), info["format"].get<std::string>().c_str(), info["content"].get<std::string>().c_str(),
               args.out.c_str(), imported.weights.arch.channels, imported.weights.arch.input_channels,
               imported.weights.tensors.size(), static_cast<long long>(parameter_count(imported.weights.arch)));
}

void add_import(CLI::App& root) {
  auto args = std::make_shared<ImportArgs>();
  auto* cmd = root.add_subcommand(
      "import", "Convert a PyTorch GR-ConvNet checkpoint (legacy pickle or zip state_dict) into a model file");
  cmd->add_option("--from", args->from, "PyTorch checkpoint (torch.save of the module or of its state_dict)")
      ->required();
  cmd->add_option("--out", args->out, "Model file to write")->required();
  cmd->callback([args] { run_import(*args); });
}

}  // namespace
GRCONV_REGISTER_COMMAND(add_import);
}  // namespace grconv::cli
