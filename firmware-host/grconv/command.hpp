#pragma once
// `grconv <verb>`: each verb lives in its own cmd_<verb>.cpp and registers itself here.
#include <CLI/CLI.hpp>

namespace grconv::cli {

using CommandFactory = void (*)(CLI::App& root);
bool register_command(CommandFactory factory);

}  // namespace grconv::cli

#define GRCONV_REGISTER_COMMAND(factory) \
  static const bool grconv_registered_##factory = ::grconv::cli::register_command(factory)
