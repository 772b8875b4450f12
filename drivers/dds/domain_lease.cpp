#include "drivers/dds/domain_lease.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "model/base/error.hpp"

namespace grconv::dds {

DomainLease::DomainLease() {
  constexpr uint32_t kFirst = 1, kCount = 200;
  const uint32_t start = static_cast<uint32_t>(::getpid()) % kCount;
  for (uint32_t i = 0; i < kCount; ++i) {
    const uint32_t id = kFirst + (start + i) % kCount;
    const std::string path = "/tmp/grconv-dds-domain-" + std::to_string(id) + ".lock";
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd < 0) continue;
    if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
      id_ = id;
      fd_ = fd;
      ::setenv("GRCONV_DDS_DOMAIN", std::to_string(id).c_str(), 1);
      return;
    }
    ::close(fd);
  }
  throw Error("DomainLease: every DDS domain id in 1..200 is held by another process");
}

DomainLease::~DomainLease() {
  if (fd_ >= 0) ::close(fd_);  // closing drops the lock
}

}  // namespace grconv::dds
