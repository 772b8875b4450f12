#pragma once
// Camera stamps in the camera tests: the stamps grconv-camera-replay says it published, and the camera stamp →
// reception latency of GraspArrays printed by `grconv-echo --info` (each line's header stamp, the camera's,
// against `_reception_ns`, the subscriber's take), nearest-rank p50 and p99.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace grconv::testing {

inline int64_t header_stamp_ns(const nlohmann::json& header) {
  return header["stamp"]["sec"].get<int64_t>() * 1'000'000'000 + header["stamp"]["nanosec"].get<int64_t>();
}

// The "published <stem> <stamp>" lines of `grconv-camera-replay -v` (its stderr): stamp → frame stem.
inline std::map<int64_t, std::string> published_stamps(const std::string& replay_stderr) {
  std::map<int64_t, std::string> stamps;
  std::istringstream in(replay_stderr);
  std::string line;
  while (std::getline(in, line)) {
    char stem[256];
    long long ns = 0;
    if (std::sscanf(line.c_str(), "grconv-camera-replay: published %255s %lld", stem, &ns) == 2) stamps[ns] = stem;
  }
  return stamps;
}

struct StampLatency {
  std::vector<double> sorted_ms;
  double p50 = 0, p99 = 0;
};

inline StampLatency stamp_to_reception(const std::vector<nlohmann::json>& arrays) {
  StampLatency l;
  for (const nlohmann::json& a : arrays)
    l.sorted_ms.push_back(double(a["_reception_ns"].get<int64_t>() - header_stamp_ns(a["header"])) * 1e-6);
  std::sort(l.sorted_ms.begin(), l.sorted_ms.end());
  if (l.sorted_ms.empty()) return l;
  const size_t n = l.sorted_ms.size();
  l.p50 = l.sorted_ms[n / 2];
  l.p99 = l.sorted_ms[std::min(n - 1, size_t(double(n) * 0.99))];
  return l;
}

}  // namespace grconv::testing
