#include <ros/ros.h>

#include <mutex>

#include "drivers/ros1/baxter_topics.hpp"

namespace grconv::ros1 {

void init_node(const std::string& name) {
  static std::once_flag once;
  std::call_once(once, [&] {
    ros::M_string remappings;
    // Anonymous: two controllers (or a test and a simulator) may share a master without evicting each other.
    ros::init(remappings, name, ros::init_options::NoSigintHandler | ros::init_options::AnonymousName);
  });
}

}  // namespace grconv::ros1
