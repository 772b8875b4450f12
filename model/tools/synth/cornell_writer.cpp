// Synthetic scenes on disk in the Cornell layout, so `grconv eval --dataset cornell` reads them unchanged.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "model/base/error.hpp"
#include "model/tools/synth/scene_generator.hpp"

namespace grconv::synth {

std::string cornell_grasp_text(const std::vector<SceneGrasp>& grasps) {
  std::string text;
  char line[64];
  for (const auto& g : grasps)
    for (const auto& p : g.corners) {
      std::snprintf(line, sizeof line, "%.2f %.2f\n", p.x(), p.y());
      text += line;
    }
  return text;
}

void write_cornell_scene(const std::string& dir, int index, const cv::Mat& rgb, const cv::Mat& depth,
                         const std::vector<SceneGrasp>& grasps) {
  if (index < 0) throw Error("synthetic scenes: negative scene index");
  if (rgb.type() != CV_8UC3 || depth.type() != CV_32FC1 || rgb.size() != depth.size())
    throw Error("synthetic scenes: expected an 8-bit RGB and a float32 depth image of the same size");
  if (grasps.empty()) throw Error("synthetic scenes: scene " + std::to_string(index) + " has no grasp");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(dir + ": cannot create folder (" + ec.message() + ")");
  char stem[32];
  std::snprintf(stem, sizeof stem, "pcd%04d", index);
  const std::string base = (std::filesystem::path(dir) / stem).string();
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  if (!cv::imwrite(base + "r.png", bgr)) throw Error(base + "r.png: write failed");
  if (!cv::imwrite(base + "d.tiff", depth)) throw Error(base + "d.tiff: write failed");
  std::ofstream out(base + "cpos.txt");
  out << cornell_grasp_text(grasps);
  if (!out) throw Error(base + "cpos.txt: write failed");
}

}  // namespace grconv::synth
