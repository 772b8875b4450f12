#pragma once
// Ground-truth and depth file readers for Cornell and Jacquard (docs/pipeline.md). Malformed content is
// reported as a GraspFileProblem naming the file and line; the readers never crash on bad input.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "model/runtime/decode/grasp_rectangle.hpp"

namespace grconv {

struct GraspFileProblem {
  std::string file;
  int line = 0;  // 1-based; 0 = the whole file
  std::string message;
  std::string to_string() const;  // "file:line: message"
};

struct GraspFileContent {
  GraspRectangles rects;
  std::vector<GraspFileProblem> problems;
};

// Cornell pcdNNNNcpos.txt: groups of four "x y" lines; point = [round_half_even(y), round_half_even(x)].
// A group with a NaN/unparsable line is skipped (as the reference does) and reported; a trailing incomplete group
// (odd number of corner lines) and an empty file are reported. The caller decides: the dataset skips an image
// whose file has problems.
GraspFileContent read_cornell_grasps(const std::string& path);
GraspFileContent parse_cornell_grasps(const std::string& text, const std::string& name);

// Jacquard *_grasps.txt: one "x;y;θ°;w;h" per line → Grasp([y, x], −θ·π/180, w, h).as_gr, then × scale.
GraspFileContent read_jacquard_grasps(const std::string& path, double scale);
GraspFileContent parse_jacquard_grasps(const std::string& text, const std::string& name, double scale);

// Cornell point cloud pcdNNNN.txt (ASCII PCD "x y z rgb index", mm) → CV_32FC1 depth in metres at the given size:
// pixel index/width, index%width = sqrt(x²+y²+z²)/1000 (float64, stored float32), other pixels 0; then inpainted
// as generate_cornell_depth.py does. Lines that are not 5 tokens or whose first token is not a number are
// ignored (header), as in the reference; an index outside the image or a bad number in a point line → Error.
cv::Mat read_cornell_pcd_depth(const std::string& path, int height = 480, int width = 640, bool inpaint = true);

// Float32 depth tiff (Cornell d.tiff, Jacquard perfect_depth.tiff, LZW or not) → CV_32FC1. Throws grconv::Error.
cv::Mat read_depth_tiff(const std::string& path);

// PNG/JPEG → CV_8UC3 in R,G,B order (as imageio). Throws grconv::Error.
cv::Mat read_rgb_image(const std::string& path);

}  // namespace grconv
