// grconv-echo TOPIC: prints the samples of one of our DDS topics as JSON lines on stdout (like
// `ros2 topic echo`). Exits after --count samples, or when --timeout seconds pass (an error when fewer than
// --count arrived), or on SIGINT/SIGTERM. Whatever a peer sends prints as one valid JSON line: NaN as null,
// bytes that are not UTF-8 as U+FFFD, and a sample that a receiver would refuse (drivers/dds/received.hpp)
// carries the reason in "_invalid".
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "common/stop_signal.hpp"
#include "drivers/dds/json.hpp"
#include "drivers/dds/received.hpp"
#include "drivers/dds/topics.hpp"
#include "model/base/error.hpp"

namespace {

struct EchoArgs {
  std::string topic;
  int64_t count = -1;
  double timeout_s = -1;
  bool info = false;
};

template <class Msg>
int echo(const grconv::dds::Participant& participant, const grconv::topics::NamedTopic& topic, const EchoArgs& args) {
  grconv::dds::Reader<Msg> reader(participant, topic.dds_name, topic.info->qos);
  Msg m;
  grconv::dds::SampleInfo info;
  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>(args.timeout_s > 0 ? args.timeout_s : 1e9));
  int64_t received = 0;
  while (!grconv::program::stop_requested() && (args.count < 0 || received < args.count)) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) break;
    const auto slice = std::min<std::chrono::steady_clock::duration>(deadline - now, std::chrono::milliseconds(100));
    if (!reader.take(m, slice, &info)) continue;
    nlohmann::json j = m;
    if (std::string why; !grconv::msg::valid(m, &why)) j["_invalid"] = why;
    if (args.info) {
      j["_source_timestamp_ns"] = info.source_timestamp_ns;
      j["_reception_ns"] = info.reception_ns;
    }
    std::fputs((j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n").c_str(), stdout);
    std::fflush(stdout);
    ++received;
  }
  if (args.count >= 0 && received < args.count && !grconv::program::stop_requested()) {
    std::fprintf(stderr, "grconv-echo: error: timed out after %g s with %lld of %lld samples on %s\n", args.timeout_s,
                 (long long)received, (long long)args.count, topic.dds_name.c_str());
    return 2;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"grconv-echo: print the samples of a grconv DDS topic as JSON lines"};
  EchoArgs args;
  int domain = -1;
  std::string topics_help = "Topic (rt/..., /... or without the slash):";
  for (const auto& t : grconv::topics::known_topics()) topics_help += std::string(" ") + t.name;
  topics_help += "; each also under a namespace, e.g. /cam1/grconv/grasps";
  app.add_option("topic", args.topic, topics_help)->required();
  app.add_option("--count", args.count, "Exit after this many samples")
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 62));
  app.add_option("--timeout", args.timeout_s, "Give up after this many seconds")->check(CLI::Range(0.001, 1e7));
  app.add_flag("--info", args.info, "Add the source timestamp and reception time (ns) to each line");
  app.add_option("--domain", domain, "DDS domain id (default: $GRCONV_DDS_DOMAIN, else 0)")->check(CLI::Range(0, 232));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    const std::optional<grconv::topics::NamedTopic> topic = grconv::topics::resolve_topic(args.topic);
    if (!topic) throw grconv::Error("unknown topic '" + args.topic + "' (see --help for the list)");
    // Handlers first: a stop request while DDS is still starting is a clean exit too.
    grconv::program::stop_on_signals();
    grconv::dds::Participant participant(domain >= 0 ? uint32_t(domain) : grconv::dds::default_domain());
    using grconv::topics::MessageType;
    switch (topic->info->type) {
      case MessageType::grasp_array: return echo<grconv::msg::GraspArray>(participant, *topic, args);
      case MessageType::edge_status: return echo<grconv::msg::EdgeStatus>(participant, *topic, args);
      case MessageType::joint_command: return echo<grconv::msg::JointCommand>(participant, *topic, args);
      case MessageType::joint_state: return echo<grconv::msg::JointState>(participant, *topic, args);
      case MessageType::gripper_command: return echo<grconv::msg::GripperCommand>(participant, *topic, args);
      case MessageType::gripper_state: return echo<grconv::msg::GripperState>(participant, *topic, args);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grconv-echo: error: %s\n", e.what());
    return 1;
  }
  return 1;
}
