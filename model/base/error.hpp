#pragma once
// One exception type for bad input: the message says what is wrong and where.
#include <stdexcept>
#include <string>

namespace grconv {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace grconv
