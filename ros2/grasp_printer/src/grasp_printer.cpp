// Prints every grasp array grconv-edge publishes: `ros2 run grasp_printer grasp_printer` for the topic
// /grconv/grasps, `... --ros-args -r __ns:=/camA` for the camera started with `grconv-edge --namespace camA`.
#include <memory>

#include "grconv_msgs/msg/grasp_array.hpp"
#include "rclcpp/rclcpp.hpp"

int main(int argc, char** argv) {
  rclcpp::init(argc, argv);
  auto node = std::make_shared<rclcpp::Node>("grasp_printer");
  // The edge node's QoS: reliable, keep-last 1, transient-local, so the newest array arrives at once on start.
  const auto qos = rclcpp::QoS(rclcpp::KeepLast(1)).reliable().transient_local();
  // A relative name: the node's namespace picks the camera.
  auto subscription = node->create_subscription<grconv_msgs::msg::GraspArray>(
      "grconv/grasps", qos, [&node](const grconv_msgs::msg::GraspArray& a) {
        RCLCPP_INFO(node->get_logger(), "camera '%s' frame %lu (%s): %zu grasps, edge latency %.1f ms",
                    a.camera_id.c_str(), static_cast<unsigned long>(a.frame_number), a.header.frame_id.c_str(),
                    a.grasps.size(), a.latency.total_ms);
        for (const auto& g : a.grasps)
          RCLCPP_INFO(node->get_logger(), "  pixel (%.0f, %.0f) angle %.2f rad q %.2f -> (%.3f, %.3f, %.3f) m%s", g.u,
                      g.v, g.angle, g.quality, g.x, g.y, g.z, g.depth_valid ? "" : " (no depth)");
      });
  rclcpp::spin(node);
  rclcpp::shutdown();
  return 0;
}
