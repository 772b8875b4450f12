#include "model/tools/dataset/dataset_record.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include "model/runtime/format/crc32.hpp"

namespace grconv {
namespace fs = std::filesystem;

namespace {

struct FolderRecord {
  std::vector<std::string> ids;
  std::vector<std::string> sources;  // canonical folder of each item's grasp file
  uint32_t labels_crc = 0;
};

}  // namespace

nlohmann::json dataset_record(const GraspDataset& dataset, const std::vector<size_t>& indices) {
  std::vector<size_t> sorted = indices;
  std::sort(sorted.begin(), sorted.end());  // the listing's order: the record does not depend on the split's
  std::map<std::string, FolderRecord> folders;
  const fs::path root = dataset.root();
  for (size_t i : sorted) {
    const DatasetItem& item = dataset.item(i);
    const fs::path grasp = item.grasp_path;
    FolderRecord& f = folders[grasp.parent_path().lexically_relative(root).generic_string()];
    f.ids.push_back(item.id);
    std::error_code ec;
    const fs::path real = fs::canonical(grasp, ec);
    f.sources.push_back(ec ? grasp.parent_path().string() : real.parent_path().string());
    std::ifstream in(grasp, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), {});
    f.labels_crc = crc32(bytes.data(), bytes.size(), f.labels_crc);
  }
  nlohmann::json out = {{"root", dataset.root()}, {"images", sorted.size()}, {"folders", nlohmann::json::array()}};
  for (auto& [name, f] : folders) {
    std::sort(f.sources.begin(), f.sources.end());
    f.sources.erase(std::unique(f.sources.begin(), f.sources.end()), f.sources.end());
    char crc[9];
    std::snprintf(crc, sizeof crc, "%08x", f.labels_crc);
    out["folders"].push_back({{"folder", name},
                              {"files_in", f.sources},
                              {"images", f.ids.size()},
                              {"first", f.ids.front()},
                              {"last", f.ids.back()},
                              {"labels_crc32", crc}});
  }
  return out;
}

}  // namespace grconv
