// grconv: import, quantize, infer, eval, synth, train, bench, calibrate.
#include <cstdio>
#include <exception>
#include <vector>

#include "grconv/command.hpp"

namespace grconv::cli {

static std::vector<CommandFactory>& registry() {
  static std::vector<CommandFactory> factories;
  return factories;
}

bool register_command(CommandFactory factory) {
  registry().push_back(factory);
  return true;
}

}  // namespace grconv::cli

int main(int argc, char** argv) {
  CLI::App app{"grconv: GR-ConvNet grasp detection on int8 CPU kernels"};
  app.require_subcommand(1);
  for (auto factory : grconv::cli::registry()) factory(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grconv: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
