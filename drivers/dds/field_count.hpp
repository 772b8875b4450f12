#pragma once
// field_count<T>(): how many fields the aggregate T has (an idlc-generated C struct or a messages.hpp mirror),
// found by counting how many brace-wrapped initializers `T{{x}, {x}, ...}` accepts. Each conversion between a
// message's C struct and its C++ mirror states how many fields it handles with
//   static_assert(msg::field_count<grconv_msgs_msg_dds__Grasp_>() == 11, "...");
// so a field added to the IDL fails to build at every conversion that does not handle it yet (docs/guide.md,
// "Adding a message field"). One brace per field keeps a C char array (a bounded string) one field, not N;
// inside the braces a std::string or std::vector takes the initializer-list constructor, so the mirrors count
// the same way. A member that `{x}` cannot initialize would end the count early; the counts asserted at the
// conversions would then no longer hold, so that cannot pass unnoticed either. C++17, for the ROS 1
// translation units (roscpp's headers) that convert the same structs.
#include <cstddef>
#include <type_traits>
#include <utility>

namespace grconv::msg {
namespace field_count_detail {

struct AnyField {  // converts to any member type; only named in unevaluated operands
  template <class T>
  operator T() const;
};

template <class T, class Indices, class = void>
struct Takes : std::false_type {};

template <class T, size_t... I>
struct Takes<T, std::index_sequence<I...>, std::void_t<decltype(T{{(void(I), AnyField{})}...})>> : std::true_type {};

}  // namespace field_count_detail

template <class T, size_t N = 0>
constexpr size_t field_count() {
  static_assert(std::is_aggregate_v<T>, "field_count counts the fields of an aggregate");
  if constexpr (field_count_detail::Takes<T, std::make_index_sequence<N + 1>>::value) return field_count<T, N + 1>();
  else return N;
}

}  // namespace grconv::msg
