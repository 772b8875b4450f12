// grconv-edge: the edge node. Camera frames → GR-ConvNet → grasps, published over Cyclone DDS
// (rt/grconv/grasps, rt/grconv/status at 1 Hz; rt/<ns>/grconv/... with --namespace). Options by flag or by a
// config file (--config, TOML/INI with the long flag names as keys; flags given on the command line win).
#include <cstdio>
#include <exception>
#include <memory>

#include <CLI/CLI.hpp>

#include "common/stop_signal.hpp"
#include "drivers/dds/dds.hpp"
#include "drivers/dds/topics.hpp"
#include "drivers/dds/viz_topics.hpp"
#include "grconv-edge/edge_node.hpp"
#include "model/base/error.hpp"
#include "model/base/paths.hpp"
#if GRCONV_ROS1_VISUALS
#include "drivers/ros1/visuals/ros1_visuals.hpp"
#endif

int main(int argc, char** argv) {
  CLI::App app{"grconv-edge: camera -> GR-ConvNet -> grasps over DDS (rt/grconv/grasps, rt/grconv/status)"};
  grconv::edge::EdgeOptions o;
  o.pipeline.decode.max_grasps = 5;
  std::string decode = "parity", crop = "auto";
  int64_t frames = -1;
  bool once = false, loop = false;
  int domain = -1;
  std::string ros_namespace;
  app.set_config("--config", "", "Read options from a TOML/INI file (keys = long option names)");
  app.add_option("--source", o.source,
                 "cornell:DIR | jacquard:DIR | replay:DIR | v4l2[:/dev/videoN[@WxH][+/dev/videoM[@WxH]]] | "
                 "ros2:NAMESPACE[,color=TOPIC][,depth=TOPIC][,info=TOPIC] | ros1:NAMESPACE[,...]")
      ->required();
  app.add_option("--model", o.model_path, "Model file (default: the bundled default model, int8 when present)");
  app.add_option("--rate", o.source_options.rate_hz, "Camera frame rate in Hz (replay)")
      ->check(CLI::Range(0.01, 1000.0))
      ->capture_default_str();
  app.add_option("--frames", frames, "Stop after this many frames (replay then loops unless --once)");
  app.add_flag("--loop", loop, "Replay: start over at the end of the folder");
  app.add_flag("--once", once, "Replay: play the folder once, even with --frames");
  app.add_option("--isa", o.network.isa,
                 "Kernel ISA for int8 models: auto, scalar, avx2, avxvnni, avx512vnni (x86-64); neon, neon_dotprod, "
                 "neon_i8mm (aarch64)")
      ->capture_default_str();
  app.add_option("--threads", o.network.threads, "Inference threads")->check(CLI::Range(1, 64))->capture_default_str();
  app.add_option("--grasps", o.pipeline.decode.max_grasps, "Grasps per frame (best first)")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app.add_option("--decode", decode, "Grasp decoding: parity (the reference) or corrected")->capture_default_str();
  app.add_option("--crop", crop, "Network window: auto, centre, full or dataset (Cornell ground-truth centre)")
      ->capture_default_str();
  app.add_option("--intrinsics", o.source_options.intrinsics_path, "Camera intrinsics JSON (grconv calibrate)");
  app.add_option("--depth-scale", o.source_options.depth_scale,
                 "Metres per unit of 16-bit depth PNGs and of a V4L2 Z16 depth node")
      ->capture_default_str();
  app.add_option("--depth-calibration", o.source_options.depth_calibration_path,
                 "v4l2:COLOUR+DEPTH: both cameras' intrinsics and the depth-to-colour extrinsics (JSON, docs/edge.md)");
  app.add_option("--camera-id", o.pipeline.camera_id, "Camera id in every sample")->capture_default_str();
  app.add_option("--frame-id", o.pipeline.frame_id, "TF frame of the grasps (camera optical frame)")
      ->capture_default_str();
  app.add_option("--status-period", o.status_period_s, "Seconds between status samples")
      ->check(CLI::Range(0.05, 3600.0))
      ->capture_default_str();
  app.add_option("--domain", domain, "DDS domain id (default: $GRCONV_DDS_DOMAIN, else 0)")->check(CLI::Range(0, 232));
  app.add_option("--namespace", ros_namespace,
                 "Publish under this ROS 2 namespace: rt/NS/grconv/grasps and rt/NS/grconv/status (one per camera on "
                 "a shared domain; grconv-controller --camera NS follows it)");
  o.visuals.overlay_rate_hz = o.visuals.markers_rate_hz = 5;
  app.add_option("--overlay-rate", o.visuals.overlay_rate_hz,
                 "Overlay image (rt/NS/grconv/overlay, sensor_msgs/Image rgb8) at most this often, Hz; 0 = off")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  app.add_flag("--overlay-roi", o.visuals.overlay.roi_only, "Overlay only the region the network saw, not the frame");
  app.add_option("--markers-rate", o.visuals.markers_rate_hz,
                 "RViz markers (rt/NS/grconv/markers, visualization_msgs/MarkerArray) at most this often, Hz; 0 = off")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  bool ros1_publish = false;
  app.add_flag(
      "--ros1-publish", ros1_publish,
      "Also publish grasps, overlay and markers over ROS 1 (the same topic names; master from $ROS_MASTER_URI)");
  app.add_flag("--verbose,-v", o.verbose, "Print the status line on stderr every period");
  app.add_flag("--throughput", o.throughput,
               "Throughput mode: preprocess the next frame while the network runs this one (more frames per "
               "second from a fast camera, up to one network time more latency; default: latency first)");
  app.add_option("--realtime", o.realtime_priority,
                 "Run the frame threads (network workers, and preprocess in throughput mode) on SCHED_FIFO at this "
                 "priority, 1-99, and lock memory: no ordinary task can preempt them mid-frame (needs root, "
                 "CAP_SYS_NICE or LimitRTPRIO=; 0 = off)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    if (once && loop) throw grconv::Error("--loop and --once contradict each other");
    o.source_options.max_frames = frames;
    if (once) o.source_options.loop = false;
    if (loop) o.source_options.loop = true;
    o.source_options.crop = grconv::camera::parse_crop_mode(crop);
    o.source_options.dds_domain = domain;
    o.pipeline.decode.mode = grconv::parse_decode_mode(decode);
    o.grasps_topic = grconv::topics::in_namespace(ros_namespace, grconv::topics::kGrasps);
    o.status_topic = grconv::topics::in_namespace(ros_namespace, grconv::topics::kStatus);
    o.visuals.overlay_topic = grconv::topics::in_namespace(ros_namespace, grconv::topics::kOverlay);
    o.visuals.markers_topic = grconv::topics::in_namespace(ros_namespace, grconv::topics::kMarkers);
    o.visuals.overlay.max_grasps = o.pipeline.decode.max_grasps;
#if GRCONV_ROS1_VISUALS
    std::unique_ptr<grconv::ros1::EdgeVisuals> ros1;  // outlives the node, whose visual thread calls it
    if (ros1_publish) {
      using grconv::ros1::ros1_topic;
      ros1 = std::make_unique<grconv::ros1::EdgeVisuals>(ros1_topic(o.grasps_topic),
                                                         ros1_topic(o.visuals.overlay_topic),
                                                         ros1_topic(o.visuals.markers_topic));
      grconv::ros1::EdgeVisuals* r = ros1.get();
      o.visuals.sinks.grasps = [r](const grconv_msgs_msg_dds__GraspArray_& m) { r->publish_grasps(m); };
      o.visuals.sinks.overlay = [r](const sensor_msgs_msg_dds__Image_& m) { r->publish_overlay(m); };
      o.visuals.sinks.markers = [r](const visualization_msgs_msg_dds__MarkerArray_& m) { r->publish_markers(m); };
    }
#else
    if (ros1_publish) throw grconv::Error("--ros1-publish: this build has no ROS 1 (GRCONV_WITH_ROS1=OFF)");
#endif
    const std::string uri = grconv::dds::ensure_dds_config();
    grconv::dds::Participant participant(domain >= 0 ? uint32_t(domain) : grconv::dds::default_domain());
    grconv::program::stop_on_signals();
    grconv::edge::EdgeNode node(o, participant);
    std::fprintf(stderr, "grconv-edge: %s -> %s (%s, hash %s) -> %s; DDS domain %u, CYCLONEDDS_URI=%s\n",
                 o.source.c_str(), o.model_path.empty() ? grconv::default_model_path().c_str() : o.model_path.c_str(),
                 node.network_description().c_str(), node.model_hash().c_str(), o.grasps_topic.c_str(),
                 participant.domain(), uri.c_str());
    node.start();
    if (o.realtime_priority > 0)
      std::fprintf(stderr, "grconv-edge: frame threads on SCHED_FIFO %d, memory locked\n", o.realtime_priority);
    bool stopping = false;
    while (!node.wait_for(std::chrono::milliseconds(100))) {
      if (grconv::program::stop_requested() && !stopping) {
        std::fprintf(stderr, "grconv-edge: stopping\n");
        node.request_stop();
        stopping = true;
      }
    }
    node.join();
    const auto c = node.counters();
    const auto s = node.latency();
    std::fprintf(stderr,
                 "grconv-edge: %llu frames captured, %llu published, %llu dropped, %llu corrupt, %llu failed; "
                 "capture-to-publish p50 %.1f ms, p99 %.1f ms\n",
                 (unsigned long long)c.captured, (unsigned long long)c.published, (unsigned long long)c.dropped,
                 (unsigned long long)c.corrupt, (unsigned long long)c.failed, double(s.p50.total_ms),
                 double(s.p99.total_ms));
    if (!node.error().empty()) return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "grconv-edge: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
