// grconv bench: the benchmark of firmware-host/grconv-bench as a verb of the CLI.
#include "grconv-bench/bench_command.hpp"
#include "grconv/command.hpp"

namespace grconv::cli {
namespace {

void add_bench(CLI::App& root) {
  configure_bench(
      *root.add_subcommand("bench", "Time preprocess + network + decode per frame against the 20 ms budget"));
}

}  // namespace
GRCONV_REGISTER_COMMAND(add_bench);
}  // namespace grconv::cli
