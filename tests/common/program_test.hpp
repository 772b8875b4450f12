#pragma once
// The tests that run our programs as processes (grconv-edge, grconv-echo, grconv-camera-replay, the controller,
// the simulators): where the build puts them, and a fixture with a fresh folder for what they write.
#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "common/child_process.hpp"
#include "common/shared_data.hpp"

namespace grconv::testing {

// Program `name` of this build.
inline std::string program(const std::string& name) { return std::string(GRCONV_BIN_DIR) + "/" + name; }

// A file of the source tree, by its path from the top (e.g. "models/default_int8.grcv").
inline std::string source_path(const std::string& path) { return std::string(GRCONV_SOURCE_DIR) + "/" + path; }

// Starts program `name` with `args`; its stdout and stderr go to <dir>/<name><n>.out and .err, n counting the
// starts in this test process, so that no two share a file.
inline std::unique_ptr<ChildProcess> start_program(const TempDir& dir, const std::string& name,
                                                   std::vector<std::string> args) {
  static int n = 0;
  args.insert(args.begin(), program(name));
  const std::string base = dir / (name + std::to_string(n++));
  return std::make_unique<ChildProcess>(args, base + ".out", base + ".err");
}

// A test with a folder of its own (removed at the end) for the files of the programs it starts.
class ProgramTest : public ::testing::Test {
 protected:
  TempDir dir;
  std::unique_ptr<ChildProcess> start(const std::string& name, std::vector<std::string> args) {
    return start_program(dir, name, std::move(args));
  }
};

}  // namespace grconv::testing
