#pragma once
// Claims a DDS domain id for this process alone on this machine (an flock on /tmp), so tests and demos
// that run side by side never see each other's samples. Sets GRCONV_DDS_DOMAIN, which child processes
// inherit and default_domain() reads.
#include <cstdint>

namespace grconv::dds {

class DomainLease {
 public:
  DomainLease();  // first free id in 1..200, starting from one derived from the pid
  ~DomainLease();
  DomainLease(const DomainLease&) = delete;
  DomainLease& operator=(const DomainLease&) = delete;
  uint32_t id() const { return id_; }

 private:
  uint32_t id_ = 0;
  int fd_ = -1;
};

}  // namespace grconv::dds
