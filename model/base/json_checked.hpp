#pragma once
// Checked reads of JSON integer members for every reader of outside JSON (calibration, pick-and-place,
// scene-camera and int8-model files). nlohmann's get<int>() converts any number: a double such as 1e53, or an
// unsigned value above INT64_MAX read as int64_t, is undefined behaviour or wraps. Here only an integer within
// [lo, hi] is accepted; anything else is a grconv::Error that names the member, the expected type and the range.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>

#include "model/base/error.hpp"

namespace grconv::json {

namespace detail {
// Appended piece by piece (g++ 12 warns falsely, -Wrestrict, on "[" + std::to_string(...)).
inline std::string range_text(int64_t lo, int64_t hi) {
  std::string r("[");
  r.append(std::to_string(lo)).append(", ").append(std::to_string(hi)).append("]");
  return r;
}
}  // namespace detail

// `where` prefixes the message (a file path, "int8 model: metadata int8.tensors.x", ...).
template <typename Int = int>
Int integer(const nlohmann::json& j, const char* key, const std::string& where,
            int64_t lo = std::numeric_limits<Int>::min(), int64_t hi = std::numeric_limits<Int>::max()) {
  static_assert(std::is_integral_v<Int> && (std::is_signed_v<Int> || sizeof(Int) < sizeof(int64_t)));
  const auto it = j.is_object() ? j.find(key) : j.end();
  // Messages appended piece by piece (g++ 12 warns falsely, -Wrestrict, on "literal" + std::string&&).
  std::string message(where);
  message.append(": '").append(key).append("'");
  if (it == j.end()) {
    message.insert(where.size() + 2, "missing member ");
    throw Error(message.append(" (an integer in ").append(detail::range_text(lo, hi)).append(")"));
  }
  if (!it->is_number_integer()) {
    message.append(" must be an integer in ").append(detail::range_text(lo, hi)).append(", not ");
    if (it->is_number_float()) message.append("a float (").append(it->dump()).append(")");
    else message.append("a ").append(it->type_name());
    throw Error(message);
  }
  // Compare in the value's own signedness: an unsigned value above INT64_MAX must not wrap to a negative one.
  const bool is_unsigned = it->is_number_unsigned();
  const uint64_t u = is_unsigned ? it->get<uint64_t>() : 0;
  const int64_t v = is_unsigned ? int64_t(u) : it->get<int64_t>();  // used only once u is known to fit
  const bool inside = is_unsigned ? hi >= 0 && u <= uint64_t(hi) && (lo <= 0 || u >= uint64_t(lo)) : v >= lo && v <= hi;
  if (!inside) {
    message.append(" = ").append(is_unsigned ? std::to_string(u) : std::to_string(v));
    throw Error(message.append(" is outside ").append(detail::range_text(lo, hi)));
  }
  return Int(v);
}

}  // namespace grconv::json
