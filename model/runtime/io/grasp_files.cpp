#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("fp-contract=off")  // reproduce the reference's rounding: no fused multiply-add
#endif

#include "model/runtime/io/grasp_files.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "model/base/error.hpp"
#include "model/runtime/preprocess/preprocess.hpp"

namespace grconv {

std::string GraspFileProblem::to_string() const {
  std::string s = file;
  if (line > 0) s.append(":").append(std::to_string(line));
  s.append(": ").append(message);
  return s;
}

namespace {

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error(path + ": read error");
  return ss.str();
}

// Lines as Python's text-mode readline sees them (universal newlines), without the terminator.
std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string cur;
  for (size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (ch == '\n' || ch == '\r') {
      lines.push_back(cur);
      cur.clear();
      if (ch == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) lines.push_back(cur);
  return lines;
}

std::vector<std::string> split_whitespace(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream ss(s);
  std::string tok;
  while (ss >> tok) out.push_back(tok);
  return out;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\f\v");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\f\v");
  return s.substr(b, e - b + 1);
}

// Python float(): decimal, exponent, inf/nan, an optional sign; no hex.
bool parse_python_float(const std::string& token, double& value) {
  std::string t = trim(token);
  if (t.empty()) return false;
  bool negative = false;
  size_t start = 0;
  if (t[0] == '+' || t[0] == '-') {
    negative = t[0] == '-';
    start = 1;
  }
  if (start >= t.size() || t[start] == '+' || t[start] == '-') return false;
  const char* b = t.data() + start;
  const char* e = t.data() + t.size();
  const auto res = std::from_chars(b, e, value, std::chars_format::general);
  if (res.ec != std::errc() || res.ptr != e) return false;
  if (negative) value = -value;
  return true;
}

std::string quoted(const std::string& s) {
  std::string q;
  q.reserve(70);
  q.push_back('\'');
  q.append(s, 0, std::min<size_t>(s.size(), 60));
  if (s.size() > 60) q.append("...");
  q.push_back('\'');
  return q;
}

}  // namespace

GraspFileContent parse_cornell_grasps(const std::string& text, const std::string& name) {
  GraspFileContent content;
  const auto lines = split_lines(text);
  auto problem = [&](int line, const std::string& msg) { content.problems.push_back({name, line, msg}); };
  bool any_content = false;
  for (const auto& l : lines) any_content |= !trim(l).empty();
  if (!any_content) {
    problem(0, "empty file: no grasp rectangles");
    return content;
  }
  for (size_t g = 0; g < lines.size(); g += 4) {
    const int first_line = int(g) + 1;
    if (g + 4 > lines.size()) {
      // The reference reads the missing lines as "" and drops the group silently; we report it.
      bool trailing_blank = true;
      for (size_t i = g; i < lines.size(); ++i) trailing_blank &= trim(lines[i]).empty();
      if (!trailing_blank)
        problem(first_line, std::to_string(lines.size() - g) +
                                " corner line(s) at the end of the file: a rectangle needs 4 (odd number of lines)");
      break;
    }
    GraspRectangle rect;
    bool ok = true;
    for (size_t k = 0; k < 4 && ok; ++k) {
      const auto tokens = split_whitespace(lines[g + k]);
      double x = 0, y = 0;
      if (tokens.size() != 2 || !parse_python_float(tokens[0], x) || !parse_python_float(tokens[1], y)) {
        problem(int(g + k) + 1, "corner " + quoted(lines[g + k]) + " is not an 'x y' number pair");
        ok = false;
      } else if (!std::isfinite(x) || !std::isfinite(y)) {
        problem(int(g + k) + 1, "corner " + quoted(lines[g + k]) + " is not finite (NaN corner)");
        ok = false;
      } else {
        // [int(round(y)), int(round(x))]: Python rounds half to even, as nearbyint in the default mode.
        rect.points[k] = Point2{std::nearbyint(y), std::nearbyint(x)};
      }
    }
    if (ok) content.rects.push_back(rect);
  }
  if (content.rects.empty() && content.problems.empty()) problem(0, "no grasp rectangles");
  return content;
}

GraspFileContent read_cornell_grasps(const std::string& path) {
  return parse_cornell_grasps(read_text_file(path), path);
}

GraspFileContent parse_jacquard_grasps(const std::string& text, const std::string& name, double scale) {
  GraspFileContent content;
  const auto lines = split_lines(text);
  auto problem = [&](int line, const std::string& msg) { content.problems.push_back({name, line, msg}); };
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string& l = lines[i];
    if (trim(l).empty()) {
      if (i + 1 != lines.size()) problem(int(i) + 1, "empty line");
      continue;
    }
    std::vector<std::string> fields;
    size_t pos = 0;
    while (true) {
      const size_t semi = l.find(';', pos);
      fields.push_back(l.substr(pos, semi == std::string::npos ? std::string::npos : semi - pos));
      if (semi == std::string::npos) break;
      pos = semi + 1;
    }
    double v[5];
    bool ok = fields.size() == 5;
    for (size_t k = 0; ok && k < 5; ++k) ok = parse_python_float(fields[k], v[k]);
    if (!ok) {
      problem(int(i) + 1, "line " + quoted(l) + " is not 'x;y;theta;w;h'");
      continue;
    }
    bool finite = true;
    for (double x : v) finite &= std::isfinite(x);
    if (!finite) {
      problem(int(i) + 1, "line " + quoted(l) + " has a NaN or infinite value");
      continue;
    }
    const double x = v[0], y = v[1], theta = v[2], w = v[3], h = v[4];
    content.rects.push_back(rectangle_from_grasp(y, x, -theta / 180.0 * std::numbers::pi, w, h));
  }
  if (lines.empty() || (content.rects.empty() && content.problems.empty()))
    problem(0, "empty file: no grasp rectangles");
  scale_rectangles(content.rects, scale);
  return content;
}

GraspFileContent read_jacquard_grasps(const std::string& path, double scale) {
  return parse_jacquard_grasps(read_text_file(path), path, scale);
}

cv::Mat read_cornell_pcd_depth(const std::string& path, int height, int width, bool inpaint) {
  if (height < 1 || width < 1) throw Error(path + ": bad depth image size");
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open point cloud");
  cv::Mat depth(height, width, CV_32FC1, cv::Scalar(0));
  std::string line;
  int line_no = 0, points = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto tokens = split_whitespace(line);
    double x = 0;
    if (tokens.size() != 5 || !parse_python_float(tokens[0], x)) continue;  // header or comment line
    double y = 0, z = 0;
    int64_t index = 0;
    const auto& it = tokens[4];
    const auto res = std::from_chars(it.data(), it.data() + it.size(), index);
    if (!parse_python_float(tokens[1], y) || !parse_python_float(tokens[2], z) || res.ec != std::errc() ||
        res.ptr != it.data() + it.size())
      throw Error(path + ":" + std::to_string(line_no) + ": point line " + quoted(line) + " is not 'x y z rgb index'");
    if (index < 0 || index >= int64_t(height) * width)
      throw Error(path + ":" + std::to_string(line_no) + ": pixel index " + std::to_string(index) + " outside " +
                  std::to_string(width) + "x" + std::to_string(height));
    const double d = std::sqrt(x * x + y * y + z * z) / 1000.0;  // mm → m, Euclidean distance
    depth.at<float>(int(index / width), int(index % width)) = float(d);
    ++points;
  }
  if (points == 0) throw Error(path + ": no points in the point cloud");
  if (!inpaint) return depth;
  cv::Mat out;
  inpaint_depth(depth, out);
  return out;
}

cv::Mat read_depth_tiff(const std::string& path) {
  cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (img.empty()) throw Error(path + ": cannot read the depth image");
  if (img.type() != CV_32FC1)
    throw Error(path + ": depth image must be single-channel float32 (metres), got OpenCV type " +
                std::to_string(img.type()));
  return img;
}

cv::Mat read_rgb_image(const std::string& path) {
  cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  if (bgr.empty()) throw Error(path + ": cannot read the colour image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return rgb;
}

}  // namespace grconv
