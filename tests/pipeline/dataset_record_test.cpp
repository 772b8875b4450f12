// The training-data record a model's metadata carries: folders of links name the folder their files are in,
// counts and id ranges follow the indices used, and a changed label changes the CRC.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "model/tools/dataset/dataset_record.hpp"
#include "pipeline_test_util.hpp"

namespace grconv {
namespace {

using testing::TempDir;
using testing::write_text;
namespace fs = std::filesystem;

constexpr const char* kRect = "300 220\n340 220\n340 260\n300 260\n";

void write_frame(const fs::path& dir, const std::string& id, const std::string& cpos) {
  fs::create_directories(dir);
  write_text((dir / (id + "cpos.txt")).string(), cpos);
  cv::imwrite((dir / (id + "r.png")).string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 90, 90)));
  cv::imwrite((dir / (id + "d.tiff")).string(), cv::Mat(480, 640, CV_32FC1, cv::Scalar(0.7)));
}

TEST(DatasetRecord, NamesWhereLinkedFilesAreAndCountsTheImagesUsed) {
  TempDir tmp;
  const fs::path real = tmp / "cornell", synth = tmp / "synth", mix = tmp / "mix";
  for (const char* id : {"pcd0150", "pcd0151", "pcd0152"}) write_frame(real, id, kRect);
  write_frame(synth, "pcd0000", kRect);
  // The layout `scripts/train_default_model.sh` builds: the real frames twice (links), the synthetic once.
  for (const char* copy : {"c0", "c1"}) {
    fs::create_directories(mix / copy);
    for (const auto& f : fs::directory_iterator(real)) fs::create_symlink(f.path(), mix / copy / f.path().filename());
  }
  fs::create_directory_symlink(synth, mix / "synth");
  const GraspDataset ds(DatasetKind::cornell, mix.string());
  ASSERT_EQ(ds.size(), 7u);
  std::vector<size_t> all(ds.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  const nlohmann::json r = dataset_record(ds, all);
  EXPECT_EQ(r["images"], 7);
  ASSERT_EQ(r["folders"].size(), 3u);
  EXPECT_EQ(r["folders"][0]["folder"], "c0");
  EXPECT_EQ(r["folders"][0]["files_in"], nlohmann::json::array({fs::canonical(real).string()}));
  EXPECT_EQ(r["folders"][0]["images"], 3);
  EXPECT_EQ(r["folders"][0]["first"], "pcd0150");
  EXPECT_EQ(r["folders"][0]["last"], "pcd0152");
  EXPECT_EQ(r["folders"][0]["labels_crc32"], r["folders"][1]["labels_crc32"]) << "the same files twice";
  EXPECT_EQ(r["folders"][2]["folder"], "synth");
  EXPECT_EQ(r["folders"][2]["files_in"], nlohmann::json::array({fs::canonical(synth).string()}));

  // A subset (a split) is counted as used, in the listing's order whatever the indices' order.
  const nlohmann::json part = dataset_record(ds, {6, 0});
  EXPECT_EQ(part["images"], 2);
  ASSERT_EQ(part["folders"].size(), 2u);
  EXPECT_EQ(part["folders"][0]["images"], 1);

  // A changed label changes the CRC of its folder.
  const std::string before = r["folders"][2]["labels_crc32"];
  write_text((synth / "pcd0000cpos.txt").string(), "301 220\n340 220\n340 260\n300 260\n");
  EXPECT_NE(dataset_record(ds, all)["folders"][2]["labels_crc32"], before);
}

}  // namespace
}  // namespace grconv
