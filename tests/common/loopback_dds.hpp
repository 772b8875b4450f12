#pragma once
// Tests talk DDS on the project's loopback configuration only, even when the shell that started them names
// another one, and in a domain of their own; the programs a test starts inherit both. (Programs left alone
// default to the same file: dds::ensure_dds_config.)
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>

#include "drivers/dds/domain_lease.hpp"

namespace grconv::testing {

inline std::string loopback_config_path() { return std::string(GRCONV_SOURCE_DIR) + "/drivers/dds/loopback.xml"; }

inline void use_loopback_dds() { ::setenv("CYCLONEDDS_URI", ("file://" + loopback_config_path()).c_str(), 1); }

// Every test process: Cyclone on the loopback configuration, in a domain of its own (leased for the whole
// process: dds::DomainLease sets GRCONV_DDS_DOMAIN).
class DdsTestEnvironment {
 public:
  DdsTestEnvironment() {
    use_loopback_dds();
    lease_ = std::make_unique<dds::DomainLease>();
  }
  uint32_t domain() const { return lease_->id(); }

 private:
  std::unique_ptr<dds::DomainLease> lease_;
};

// The process's environment, set up on first use.
inline DdsTestEnvironment& dds_env() {
  static DdsTestEnvironment env;
  return env;
}

}  // namespace grconv::testing
