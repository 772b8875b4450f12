// grconv-can-drive-sim: simulated CiA 402 drives (one per node of a bus configuration) as their own process, on
// a socketpair end (--fd), a listening unix seqpacket bus (--listen) or a SocketCAN interface (--iface vcan0).
// With --control, stdin takes one command per line and stdout answers each with one JSON line:
//   stats | silence NODE | resume NODE | fault NODE CODE | stuck NODE 0|1 | bus-off | error-passive |
//   raw ID DLC [BYTES…] (hex; any DLC, for malformed-frame tests) | rawsize N | reset-stats | quit
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "common/stop_signal.hpp"
#include "drivers/can/bus_config.hpp"
#include "drivers/can/can_error.hpp"
#include "drivers/can/seqpacket_transport.hpp"
#include "drivers/can/sim_drive.hpp"
#include "drivers/can/socketcan_transport.hpp"

namespace {

using grconv::can::CanError;
using grconv::can::CanErrorKind;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string config = grconv::can::default_bus_config_path();
  int fd = -1;
  std::string listen;
  std::string iface;
  std::string nodes;  // comma-separated node ids or names; empty = all
  bool control = false;
  int sync_timeout_ms = 0;
  bool realtime = true;
};

std::vector<grconv::can::SimDriveConfig> select_drives(const grconv::can::BusConfig& bus, const Options& o) {
  std::vector<grconv::can::SimDriveConfig> all = grconv::can::sim_drives_from(bus);
  for (auto& d : all)
    if (o.sync_timeout_ms > 0) d.sync_timeout = std::chrono::milliseconds(o.sync_timeout_ms);
  if (o.nodes.empty()) return all;
  std::vector<grconv::can::SimDriveConfig> chosen;
  std::stringstream ss(o.nodes);
  std::string item;
  while (std::getline(ss, item, ',')) {
    int id = bus.find(item) >= 0 ? bus.nodes[static_cast<std::size_t>(bus.find(item))].node_id
                                 : std::atoi(item.c_str());
    bool found = false;
    for (const auto& d : all)
      if (d.node_id == id) {
        chosen.push_back(d);
        found = true;
      }
    if (!found) throw CanError(CanErrorKind::config, "--nodes: '" + item + "' is not a node of " + o.config);
  }
  return chosen;
}

std::unique_ptr<grconv::can::CanTransport> open_bus(const Options& o, grconv::can::SeqpacketListener* listener) {
  if (o.fd >= 0) return std::make_unique<grconv::can::SeqpacketTransport>(o.fd, "fd:" + std::to_string(o.fd));
  if (!o.iface.empty()) return std::make_unique<grconv::can::SocketCanTransport>(o.iface);
  while (!grconv::program::stop_requested()) {
    if (auto t = listener->accept(std::chrono::milliseconds(200))) return t;
  }
  return nullptr;
}

nlohmann::json stats_json(grconv::can::SimBus& bus) {
  const auto& s = bus.stats();
  nlohmann::json j{{"frames", s.frames},
                   {"syncs", s.syncs},
                   {"sync_counter_gaps", s.sync_counter_gaps},
                   {"max_sync_interval_us", s.max_sync_interval_ns / 1000.0},
                   {"min_sync_interval_us", s.min_sync_interval_ns / 1000.0},
                   {"malformed", s.malformed},
                   {"unknown", s.unknown}};
  nlohmann::json nodes = nlohmann::json::array();
  for (const auto& d : bus.drives()) {
    nodes.push_back({{"node", d.node_id()},
                     {"nmt", grconv::can::canopen::to_string(d.nmt())},
                     {"state", grconv::can::cia402::to_string(d.state())},
                     {"position", d.position()},
                     {"target", d.target()},
                     {"heartbeat_ms", d.heartbeat_period_ms()},
                     {"rpdos", d.rpdos()},
                     {"tpdos", d.tpdos()},
                     {"emcys", d.emcys()},
                     {"silent", d.silent()}});
  }
  j["nodes"] = nodes;
  return j;
}

// Executes one control line; returns the JSON reply. Sets `quit` on "quit".
nlohmann::json run_command(const std::string& line, grconv::can::SimBus& bus, grconv::can::CanTransport* transport,
                           grconv::can::FrameOut& out, bool& quit) {
  std::istringstream in(line);
  std::string cmd;
  in >> cmd;
  const auto drive_arg = [&]() -> grconv::can::SimDrive& {
    int id = -1;
    if (!(in >> id)) throw CanError(CanErrorKind::bad_argument, cmd + ": needs a node id");
    auto* d = bus.find(static_cast<std::uint8_t>(id));
    if (!d || id < 1 || id > 127)
      throw CanError(CanErrorKind::bad_argument, cmd + ": no simulated node " + std::to_string(id));
    return *d;
  };
  auto* seq = dynamic_cast<grconv::can::SeqpacketTransport*>(transport);
  if (cmd == "stats") return stats_json(bus);
  if (cmd == "reset-stats") {
    bus.reset_stats();
    return {{"ok", true}};
  }
  if (cmd == "quit") {
    quit = true;
    return {{"ok", true}};
  }
  if (cmd == "silence" || cmd == "resume") {
    drive_arg().set_silent(cmd == "silence");
    return {{"ok", true}};
  }
  if (cmd == "stuck") {
    auto& d = drive_arg();
    int on = 1;
    in >> on;
    d.set_stuck(on != 0);
    return {{"ok", true}};
  }
  if (cmd == "fault") {
    auto& d = drive_arg();
    std::string code = "1000";
    in >> code;
    d.inject_fault(static_cast<std::uint16_t>(std::stoul(code, nullptr, 16)), out);
    return {{"ok", true}};
  }
  if (!transport) throw CanError(CanErrorKind::io, cmd + ": no master connected");
  if (cmd == "bus-off" || cmd == "error-passive") {
    if (!seq) throw CanError(CanErrorKind::bad_argument, cmd + ": only the seqpacket bus can inject error frames");
    seq->send_error_frame(cmd == "bus-off" ? grconv::can::make_bus_off_frame()
                                           : grconv::can::make_error_passive_frame(130, 0));
    return {{"ok", true}};
  }
  if (cmd == "raw") {
    if (!seq) throw CanError(CanErrorKind::bad_argument, "raw: only on the seqpacket bus");
    std::string id, dlc, byte;
    in >> id >> dlc;
    ::can_frame f{};
    f.can_id = static_cast<canid_t>(std::stoul(id, nullptr, 16));
    f.len = static_cast<std::uint8_t>(std::stoul(dlc, nullptr, 16));
    for (int i = 0; i < 8 && (in >> byte); ++i) f.data[i] = static_cast<std::uint8_t>(std::stoul(byte, nullptr, 16));
    seq->send_raw(&f, sizeof f);
    return {{"ok", true}};
  }
  if (cmd == "rawsize") {
    if (!seq) throw CanError(CanErrorKind::bad_argument, "rawsize: only on the seqpacket bus");
    std::size_t n = 0;
    in >> n;
    std::vector<unsigned char> bytes(std::min<std::size_t>(n, 256), 0);
    seq->send_raw(bytes.data(), bytes.size());
    return {{"ok", true}};
  }
  throw CanError(CanErrorKind::bad_argument, "unknown command '" + cmd + "'");
}

void flush(grconv::can::CanTransport* transport, grconv::can::FrameOut& out) {
  if (transport) {
    for (const ::can_frame& f : out) transport->send(f);
  }
  out.clear();
}

int run(const Options& o) {
  const grconv::can::BusConfig config = grconv::can::load_bus_config(o.config);
  grconv::can::SimBus bus(select_drives(config, o));
  std::unique_ptr<grconv::can::SeqpacketListener> listener;
  if (!o.listen.empty()) listener = std::make_unique<grconv::can::SeqpacketListener>(o.listen);

  std::unique_ptr<grconv::can::CanTransport> transport = open_bus(o, listener.get());
  if (!transport) return 0;
  std::fprintf(stderr, "grconv-can-drive-sim: %zu drives on %s\n", bus.drives().size(), transport->name().c_str());
  grconv::can::FrameOut out;
  out.reserve(1024);
  bus.power_on(Clock::now(), out);
  flush(transport.get(), out);

  std::string control_buffer;
  bool quit = false;
  while (!quit && !grconv::program::stop_requested()) {
    // Between masters (listening), the listener is polled instead, so control commands are still answered.
    const int bus_fd = transport ? transport->poll_fd() : listener ? listener->fd() : -1;
    pollfd fds[2] = {{bus_fd, POLLIN, 0}, {o.control ? 0 : -1, POLLIN, 0}};
    const int n = ::poll(fds, 2, 1);  // 1 ms: heartbeat and watchdog resolution
    if (n < 0 && errno != EINTR) throw CanError(CanErrorKind::io, std::string("poll: ") + std::strerror(errno));
    if (!transport && listener && (fds[0].revents & POLLIN)) {
      transport = listener->accept(std::chrono::milliseconds(0));
      if (transport) std::fprintf(stderr, "grconv-can-drive-sim: master connected on %s\n", transport->name().c_str());
    }
    try {
      ::can_frame f{};
      grconv::can::RxInfo info;
      while (transport && transport->receive(f, std::chrono::nanoseconds(0), &info)) {
        // Motion integrates over SYNC arrival times, as a drive handling each SYNC on arrival would, even when
        // this process was not scheduled for a while.
        bus.handle_frame(f, grconv::can::steady_arrival(info), out);
        flush(transport.get(), out);
      }
      bus.tick(Clock::now(), out);
      flush(transport.get(), out);
    } catch (const CanError& e) {
      out.clear();
      if (e.kind() == CanErrorKind::peer_closed) {
        if (!listener) return 0;  // our master is gone: so are we
        std::fprintf(stderr, "grconv-can-drive-sim: master left; waiting for the next one\n");
        transport.reset();
      } else if (e.kind() != CanErrorKind::malformed_frame) {
        // A full TX queue or a bus error: a real drive would drop the frame too. Report and go on.
        std::fprintf(stderr, "grconv-can-drive-sim: %s\n", e.what());
      }
    }
    if (o.control && (fds[1].revents & (POLLIN | POLLHUP))) {
      char buf[1024];
      const ssize_t r = ::read(0, buf, sizeof buf);
      if (r == 0) break;  // our parent closed the control channel
      if (r > 0) control_buffer.append(buf, static_cast<std::size_t>(r));
      for (auto nl = control_buffer.find('\n'); nl != std::string::npos; nl = control_buffer.find('\n')) {
        const std::string line = control_buffer.substr(0, nl);
        control_buffer.erase(0, nl + 1);
        nlohmann::json reply;
        try {
          reply = run_command(line, bus, transport.get(), out, quit);
          flush(transport.get(), out);
        } catch (const std::exception& e) {
          reply = {{"ok", false}, {"error", e.what()}};
        }
        std::printf("%s\n", reply.dump().c_str());
        std::fflush(stdout);
      }
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"grconv-can-drive-sim: simulated CiA 402 drives (one per configured node) on a CAN bus"};
  Options o;
  app.add_option("--config", o.config, "bus configuration (YAML)")->check(CLI::ExistingFile)->capture_default_str();
  auto* fd = app.add_option("--fd", o.fd, "an inherited SOCK_SEQPACKET socket (the other end is the master)");
  auto* listen = app.add_option("--listen", o.listen,
                                "listen for one master at a unix seqpacket address (path or @name)");
  auto* iface = app.add_option("--iface", o.iface, "a SocketCAN interface (e.g. vcan0)");
  fd->excludes(listen)->excludes(iface);
  listen->excludes(iface);
  app.add_option("--nodes", o.nodes, "simulate only these nodes (ids or names, comma-separated)");
  app.add_flag("--control", o.control, "read commands on stdin, answer JSON lines on stdout");
  app.add_option("--sync-timeout-ms", o.sync_timeout_ms, "fault a drive that sees no SYNC this long while enabled");
  bool no_realtime = false;
  app.add_flag("--no-realtime", no_realtime, "do not ask for SCHED_FIFO (by default tried, ignored if not permitted)");
  try {
    app.parse(argc, argv);
    if (o.fd < 0 && o.listen.empty() && o.iface.empty())
      throw CLI::ValidationError("one of --fd, --listen, --iface is required");
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  o.realtime = !no_realtime;
  if (o.realtime) {
    // Drives answer every SYNC within the cycle; under load that needs a real-time priority (below the
    // master's 50). Without CAP_SYS_NICE this fails and the simulator runs at normal priority.
    sched_param sp{};
    sp.sched_priority = 40;
    (void)sched_setscheduler(0, SCHED_FIFO, &sp);
  }
  grconv::program::stop_on_signals();
  ::signal(SIGPIPE, SIG_IGN);
  try {
    return run(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grconv-can-drive-sim: error: %s\n", e.what());
    return 1;
  }
}
