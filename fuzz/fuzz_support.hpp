#pragma once
// Shared by the fuzz targets: a scratch file for parsers that take a path, and the rule every target
// enforces: bad input may only ever surface as grconv::Error (anything else escaping is a finding).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace grconv::fuzz {

inline std::span<const uint8_t> bytes(const uint8_t* data, size_t size) { return {data, size}; }
inline std::string text(const uint8_t* data, size_t size) { return {reinterpret_cast<const char*>(data), size}; }

// One file per process (libFuzzer runs inputs one after another), rewritten for each input.
inline const std::string& scratch_path(std::string_view suffix) {
  static const std::string path = [&] {
    const char* dir = std::getenv("TMPDIR");
    return std::string(dir && *dir ? dir : "/tmp") + "/grconv-fuzz-" + std::to_string(::getpid()) + std::string(suffix);
  }();
  return path;
}
inline const std::string& write_scratch(const uint8_t* data, size_t size, std::string_view suffix) {
  const std::string& path = scratch_path(suffix);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error("fuzz harness: cannot write " + path);
  if (size) std::fwrite(data, 1, size, f);
  std::fclose(f);
  return path;
}

}  // namespace grconv::fuzz
