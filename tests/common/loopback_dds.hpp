#pragma once
// Tests talk DDS on the project's loopback configuration only, even when the shell that started them names
// another one; the programs a test starts inherit it. (Programs left alone default to the same file:
// dds::ensure_dds_config.)
#include <cstdlib>
#include <string>

namespace grconv::testing {

inline std::string loopback_config_path() { return std::string(GRCONV_SOURCE_DIR) + "/drivers/dds/loopback.xml"; }

inline void use_loopback_dds() { ::setenv("CYCLONEDDS_URI", ("file://" + loopback_config_path()).c_str(), 1); }

}  // namespace grconv::testing
