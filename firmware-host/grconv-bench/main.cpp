// grconv-bench: `grconv bench` as a program of its own, linking the runtime only (the edge package ships it
// for timing a board; the offline tools of the `grconv` CLI stay off the board).
#include <cstdio>
#include <exception>

#include "grconv-bench/bench_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"grconv-bench: preprocess + network + decode per frame against the 20 ms budget"};
  grconv::cli::configure_bench(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grconv-bench: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
