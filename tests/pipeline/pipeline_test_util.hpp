#pragma once
// Helpers for the pipeline tests: reference-case files from ../shared and small fixture writers.
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/shared_data.hpp"
#include "model/base/error.hpp"
#include "model/runtime/io/npy.hpp"

namespace grconv::testing {

inline std::string reference_case(const std::string& name) { return "models/reference_cases/" + name; }
inline std::string golden_dir_rel() { return "models/grconvnet3_cornell_rgbd_ch16"; }

inline nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open");
  return nlohmann::json::parse(in);
}

// Any numeric npy array as doubles (C order).
inline std::vector<double> to_doubles(const NpyArray& a) {
  const size_t n = size_t(shape_numel(a.shape));
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) {
    const uint8_t* p = a.bytes.data() + i * a.item_size();
    switch (a.dtype) {
      case NpyDtype::f64: std::memcpy(&out[i], p, 8); break;
      case NpyDtype::f32: {
        float f;
        std::memcpy(&f, p, 4);
        out[i] = f;
        break;
      }
      case NpyDtype::i64: {
        int64_t v;
        std::memcpy(&v, p, 8);
        out[i] = double(v);
        break;
      }
      case NpyDtype::i32: {
        int32_t v;
        std::memcpy(&v, p, 4);
        out[i] = double(v);
        break;
      }
      case NpyDtype::u8: out[i] = double(*p); break;
      default: throw Error("to_doubles: unsupported dtype");
    }
  }
  return out;
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// Units in the last place between two floats (0 when equal).
inline int64_t ulp_distance(float a, float b) {
  int32_t ia, ib;
  std::memcpy(&ia, &a, 4);
  std::memcpy(&ib, &b, 4);
  if (ia < 0) ia = int32_t(0x80000000u - uint32_t(ia));
  if (ib < 0) ib = int32_t(0x80000000u - uint32_t(ib));
  return std::abs(int64_t(ia) - int64_t(ib));
}

}  // namespace grconv::testing
