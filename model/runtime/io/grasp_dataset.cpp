#include "model/runtime/io/grasp_dataset.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "model/base/error.hpp"

namespace grconv {

namespace fs = std::filesystem;

DatasetKind parse_dataset_kind(const std::string& text) {
  if (text == "cornell") return DatasetKind::cornell;
  if (text == "jacquard") return DatasetKind::jacquard;
  throw Error("dataset '" + text + "': expected cornell or jacquard");
}

const char* to_string(DatasetKind kind) { return kind == DatasetKind::cornell ? "cornell" : "jacquard"; }

namespace {

bool ends_with(const std::string& s, const std::string& suffix) { return s.ends_with(suffix); }

std::string replace_suffix(const std::string& path, const std::string& suffix, const std::string& with) {
  return path.substr(0, path.size() - suffix.size()) + with;
}

// Image number of a Cornell id ("pcd0190" → 190), -1 when there is none.
long cornell_number(const std::string& text) {
  std::string digits;
  for (char c : text)
    if (c >= '0' && c <= '9') digits += c;
  if (digits.empty() || digits.size() > 9) return -1;
  return std::stol(digits);
}

// z.txt ("<image number> <object id> ..." per line) → image number → object id.
std::map<long, std::string> read_object_map(const fs::path& file) {
  std::map<long, std::string> map;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string image, object;
    if (!(ss >> image >> object)) continue;
    const long n = cornell_number(image);
    if (n >= 0) map[n] = object;
  }
  return map;
}

void list_cornell(const fs::path& root, std::vector<DatasetItem>& items) {
  std::vector<std::string> files;
  auto scan = [&](const fs::path& dir) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && name.starts_with("pcd") && ends_with(name, "cpos.txt"))
        files.push_back(e.path().string());
    }
  };
  scan(root);
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(root, ec))
    if (e.is_directory()) scan(e.path());
  std::sort(files.begin(), files.end());
  std::map<std::string, std::map<long, std::string>> object_maps;  // folder → z.txt content
  const bool flat = std::all_of(files.begin(), files.end(),
                                [&](const std::string& f) { return fs::path(f).parent_path() == root; });
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string& f = files[i];
    DatasetItem item;
    item.grasp_path = f;
    const std::string base = replace_suffix(f, "cpos.txt", "");
    item.id = fs::path(base).filename().string();
    item.depth_path = base + "d.tiff";
    if (!fs::exists(item.depth_path) && fs::exists(base + ".txt")) item.depth_path = base + ".txt";
    item.rgb_path = base + "r.png";
    const fs::path folder = fs::path(f).parent_path();
    auto it = object_maps.find(folder.string());
    if (it == object_maps.end()) {
      std::map<long, std::string> m;
      for (const fs::path& z : {folder / "z.txt", root / "z.txt"})
        if (m.empty() && fs::exists(z)) m = read_object_map(z);
      it = object_maps.emplace(folder.string(), std::move(m)).first;
    }
    const long number = cornell_number(item.id);
    if (auto o = it->second.find(number); o != it->second.end()) {
      item.object = "object-" + o->second;
    } else if (!flat) {
      item.object = "folder-" + folder.filename().string();
    } else {
      item.object = "run-" + std::to_string(i / 5);  // no object ids at all: contiguous runs (documented)
    }
    items.push_back(std::move(item));
  }
}

void list_jacquard(const fs::path& root, std::vector<DatasetItem>& items) {
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& d : fs::directory_iterator(root, ec)) {
    if (!d.is_directory()) continue;
    std::error_code ec2;
    for (const auto& e : fs::directory_iterator(d.path(), ec2)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && ends_with(name, "_grasps.txt")) files.push_back(e.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    DatasetItem item;
    item.grasp_path = f;
    const std::string base = replace_suffix(f, "grasps.txt", "");
    item.id = fs::path(replace_suffix(f, "_grasps.txt", "")).filename().string();
    item.depth_path = base + "perfect_depth.tiff";
    item.rgb_path = base + "RGB.png";
    item.object = fs::path(f).parent_path().filename().string();
    items.push_back(std::move(item));
  }
}

std::string join_problems(const std::vector<GraspFileProblem>& problems) {
  std::string s;
  for (size_t i = 0; i < problems.size(); ++i) s += (i ? "; " : "") + problems[i].to_string();
  return s;
}

}  // namespace

GraspDataset::GraspDataset(DatasetKind kind, const std::string& root, int output_size)
    : kind_(kind), root_(root), output_size_(output_size) {
  if (output_size_ < 8 || output_size_ > 4096) throw Error("dataset: output size out of range");
  if (!fs::is_directory(root_)) throw Error(root_ + ": not a folder");
  if (kind_ == DatasetKind::cornell) list_cornell(root_, items_);
  else list_jacquard(root_, items_);
  if (items_.empty())
    throw Error(root_ + ": no " + std::string(to_string(kind_)) + " grasp files found (" +
                (kind_ == DatasetKind::cornell ? "pcd*cpos.txt in it or its sub-folders" : "*/*_grasps.txt") + ")");
}

GraspRectangles GraspDataset::ground_truth(size_t i, std::vector<GraspFileProblem>* problems) const {
  const DatasetItem& it = item(i);
  const int s = output_size_;
  const double c = double(s / 2);
  GraspFileContent content = kind_ == DatasetKind::cornell ? read_cornell_grasps(it.grasp_path)
                                                           : read_jacquard_grasps(it.grasp_path, double(s) / 1024.0);
  if (problems) problems->insert(problems->end(), content.problems.begin(), content.problems.end());
  GraspRectangles& rects = content.rects;
  if (rects.empty()) return rects;
  if (kind_ == DatasetKind::cornell) {
    const PixelIndex center = rectangles_center(rects);
    const CropWindow crop = crop_around(int(center.row), int(center.col), 480, 640, s);
    rotate_rectangles(rects, 0.0, double(center.row), double(center.col));
    offset_rectangles(rects, -crop.top, -crop.left);
    zoom_rectangles(rects, 1.0, c, c);
  } else {
    rotate_rectangles(rects, 0.0, c, c);
    zoom_rectangles(rects, 1.0, c, c);
  }
  return rects;
}

Example GraspDataset::load(size_t i, bool strict) const {
  const DatasetItem& it = item(i);
  std::vector<GraspFileProblem> problems;
  Example ex;
  ex.gt = ground_truth(i, &problems);
  if (strict && !problems.empty()) throw Error("malformed ground truth: " + join_problems(problems));
  if (ex.gt.empty()) throw Error(it.grasp_path + ": no usable grasp rectangle");
  if (kind_ == DatasetKind::cornell) {
    ex.frame.depth = ends_with(it.depth_path, ".txt") ? read_cornell_pcd_depth(it.depth_path)
                                                      : read_depth_tiff(it.depth_path);
    ex.frame.rgb = read_rgb_image(it.rgb_path);
    const GraspFileContent raw = read_cornell_grasps(it.grasp_path);
    const PixelIndex center = rectangles_center(raw.rects);
    if (ex.frame.rgb.rows != 480 || ex.frame.rgb.cols != 640)
      throw Error(it.rgb_path + ": Cornell images are 640x480, this one is " + std::to_string(ex.frame.rgb.cols) + "x" +
                  std::to_string(ex.frame.rgb.rows));
    ex.crop = crop_around(int(center.row), int(center.col), 480, 640, output_size_);
  } else {
    ex.frame.depth = read_depth_tiff(it.depth_path);
    ex.frame.rgb = read_rgb_image(it.rgb_path);
    if (ex.frame.rgb.rows != 1024 || ex.frame.rgb.cols != 1024)
      throw Error(it.rgb_path + ": Jacquard images are 1024x1024, this one is " + std::to_string(ex.frame.rgb.cols) +
                  "x" + std::to_string(ex.frame.rgb.rows));
    ex.crop = full_frame(1024, 1024);
  }
  if (ex.frame.depth.size() != ex.frame.rgb.size())
    throw Error(it.depth_path + ": depth size differs from the colour image " + it.rgb_path);
  return ex;
}

}  // namespace grconv
