#pragma once
// The benchmark's command line, shared by the edge package's grconv-bench and the CLI's `grconv bench`.
#include <CLI/CLI.hpp>

namespace grconv::cli {

// Adds the options and the callback that runs the benchmark to `app` (a program's root or a subcommand).
void configure_bench(CLI::App& app);

}  // namespace grconv::cli
