#include "model/base/paths.hpp"

#include <cstdlib>
#include <filesystem>

#ifndef GRCONV_SOURCE_TREE
#define GRCONV_SOURCE_TREE ""
#endif

namespace grconv {
namespace fs = std::filesystem;

std::string data_dir() {
  if (const char* env = std::getenv("GRCONV_DATA_DIR"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "grconv";
    if (fs::exists(installed / "models", ec)) return installed.string();
  }
  return GRCONV_SOURCE_TREE;
}

std::string default_model_path() {
  const fs::path models = fs::path(data_dir()) / "models";
  std::error_code ec;
  if (fs::exists(models / "default_int8.grcv", ec)) return (models / "default_int8.grcv").string();
  return (models / "default.grcv").string();
}

std::string loopback_dds_config() {
  const fs::path dir = data_dir();
  std::error_code ec;
  if (fs::exists(dir / "dds" / "loopback.xml", ec)) return (dir / "dds" / "loopback.xml").string();
  return (dir / "drivers" / "dds" / "loopback.xml").string();
}

}  // namespace grconv
