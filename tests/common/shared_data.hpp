#pragma once
// Access to ../shared (reference checkpoint, golden outputs, dataset samples): tests skip with a message
// when it is absent.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace grconv::testing {

inline std::string shared_dir() {
  if (const char* env = std::getenv("GRCONV_SHARED_DIR"); env && *env) return env;
  return GRCONV_SHARED_DIR;
}
inline std::string shared_path(const std::string& rel) { return shared_dir() + "/" + rel; }
inline std::string reference_model_dir() { return shared_path("models/grconvnet3_cornell_rgbd_ch16"); }

#define GRCONV_REQUIRE_SHARED(rel)                                                         \
  do {                                                                                     \
    if (!std::filesystem::exists(::grconv::testing::shared_path(rel)))                     \
      GTEST_SKIP() << "../shared/" << (rel) << " is absent: skipping reference-data test"; \
  } while (0)

// A fresh temporary folder per test, removed at the end.
class TempDir {
 public:
  TempDir() {
    path_ = std::filesystem::temp_directory_path() /
            ("grconv-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string str() const { return path_.string(); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  static int& counter() {
    static int c = 0;
    return c;
  }
  std::filesystem::path path_;
};

}  // namespace grconv::testing
