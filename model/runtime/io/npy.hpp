#pragma once
// NumPy .npy / .npz reading and writing (C order; little-endian f4, f8, u1, i1, i4, i8, u2, b1).
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "model/base/tensor.hpp"

namespace grconv {

enum class NpyDtype { f32, f64, u8, i8, i32, i64, u16, boolean };

struct NpyArray {
  NpyDtype dtype = NpyDtype::f32;
  Shape shape;
  std::vector<uint8_t> bytes;  // raw little-endian data, C order

  size_t item_size() const;
  Tensor to_float() const;  // converts any numeric dtype to float32
};

size_t npy_item_size(NpyDtype dtype);

// The longest .npy header accepted (numpy's own default max_header_size).
inline constexpr size_t kMaxNpyHeaderBytes = 10000;

// Parse a complete .npy byte image; throws grconv::Error naming the problem (`what` names the source).
NpyArray parse_npy(std::span<const uint8_t> data, const std::string& what);
std::vector<uint8_t> serialize_npy(const NpyArray& array);

NpyArray read_npy(const std::string& path);
Tensor read_npy_float(const std::string& path);
void write_npy(const std::string& path, const Tensor& tensor);
void write_npy(const std::string& path, const NpyArray& array);

// .npz: member names without the ".npy" suffix.
std::map<std::string, NpyArray> read_npz(const std::string& path);
void write_npz(const std::string& path, const std::map<std::string, Tensor>& arrays);

NpyArray make_npy(const Tensor& tensor);

}  // namespace grconv
