// Dataset listing and loading on fixture folders written here, and the splits.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include <opencv2/imgcodecs.hpp>

#include "model/tools/dataset/dataset_split.hpp"
#include "model/runtime/io/grasp_dataset.hpp"
#include "pipeline_test_util.hpp"

namespace grconv {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;
using testing::write_text;

void write_cornell_image(const std::string& dir, const std::string& id, const std::string& cpos) {
  fs::create_directories(dir);
  write_text(dir + "/" + id + "cpos.txt", cpos);
  cv::imwrite(dir + "/" + id + "d.tiff", cv::Mat(480, 640, CV_32FC1, cv::Scalar(0.6)));
  cv::imwrite(dir + "/" + id + "r.png", cv::Mat(480, 640, CV_8UC3, cv::Scalar(0, 128, 255)));
}

const char* kRect = "300 200\n350 200\n350 230\n300 230\n";

TEST(CornellDataset, ListsSortedFilesAndLoadsTheReferenceCrop) {
  TempDir root;
  write_cornell_image(root / "02", "pcd0200", kRect);
  write_cornell_image(root / "01", "pcd0101", "600 450\n630 450\n630 470\n600 470\n");  // near the corner
  write_cornell_image(root / "01", "pcd0100", kRect);
  GraspDataset ds(DatasetKind::cornell, root.str());
  ASSERT_EQ(ds.size(), 3u);
  EXPECT_EQ(ds.item(0).id, "pcd0100");
  EXPECT_EQ(ds.item(1).id, "pcd0101");
  EXPECT_EQ(ds.item(2).id, "pcd0200");
  EXPECT_EQ(ds.item(0).object, "folder-01");
  const Example ex = ds.load(0);
  // Mean corner (row 215, col 325) → window left = 325 − 112 = 213, top = 215 − 112 = 103.
  EXPECT_EQ(ex.crop.top, 103);
  EXPECT_EQ(ex.crop.left, 213);
  EXPECT_EQ(ex.crop.size, 224);
  ASSERT_EQ(ex.gt.size(), 1u);
  EXPECT_EQ(ex.gt[0].points[0].row, 200 - 103);
  EXPECT_EQ(ex.gt[0].points[0].col, 300 - 213);
  EXPECT_EQ(ex.frame.rgb.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 128, 0));  // stored BGR → RGB
  const Example corner = ds.load(1);                                    // clamped into the frame
  EXPECT_EQ(corner.crop.top, 480 - 224);
  EXPECT_EQ(corner.crop.left, 640 - 224);
}

TEST(CornellDataset, MalformedFilesSkipTheImageWithFileAndLine) {
  TempDir root;
  write_cornell_image(root.str(), "pcd0100", kRect);
  write_cornell_image(root.str(), "pcd0101", std::string(kRect) + "1 2\nNaN NaN\n3 4\n5 6\n");
  write_cornell_image(root.str(), "pcd0102", "");
  write_cornell_image(root.str(), "pcd0103", std::string(kRect) + "1 2\n");
  GraspDataset ds(DatasetKind::cornell, root.str());
  ASSERT_EQ(ds.size(), 4u);
  EXPECT_NO_THROW(ds.load(0));
  for (size_t i : {1u, 2u, 3u}) {
    try {
      ds.load(i);
      ADD_FAILURE() << "expected an error for " << ds.item(i).id;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(ds.item(i).grasp_path), std::string::npos) << e.what();
    }
  }
  try {
    ds.load(1);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cpos.txt:6"), std::string::npos) << e.what();
  }
  // The reference's leniency: the NaN rectangle is dropped, the image kept.
  EXPECT_EQ(ds.load(1, false).gt.size(), 1u);
  // A missing image is an error too.
  fs::remove(root / "pcd0100r.png");
  EXPECT_THROW(ds.load(0), Error);
}

TEST(CornellDataset, UsesThePointCloudWhenTheTiffIsMissing) {
  TempDir root;
  write_text(root / "pcd0100cpos.txt", kRect);
  cv::imwrite(root / "pcd0100r.png", cv::Mat(480, 640, CV_8UC3, cv::Scalar(1, 2, 3)));
  std::string pcd = "# .PCD v.7\nFIELDS x y z rgb index\nDATA ascii\n";
  for (int i = 0; i < 480 * 640; i += 7) pcd += "0 0 700 0 " + std::to_string(i) + "\n";
  write_text(root / "pcd0100.txt", pcd);
  GraspDataset ds(DatasetKind::cornell, root.str());
  EXPECT_TRUE(ds.item(0).depth_path.ends_with("pcd0100.txt"));
  const Example ex = ds.load(0);
  EXPECT_NEAR(ex.frame.depth.at<float>(0, 0), 0.7f, 1e-6f);
  EXPECT_NEAR(ex.frame.depth.at<float>(0, 1), 0.7f, 1e-3f);  // inpainted
}

TEST(CornellDataset, ObjectIdsFromZTxt) {
  TempDir root;
  for (int i = 0; i < 4; ++i) write_cornell_image(root.str(), "pcd010" + std::to_string(i), kRect);
  write_text(root / "z.txt", "100 7 mug\n101 7 mug\n102 9 shoe\n103 9 shoe\n");
  GraspDataset ds(DatasetKind::cornell, root.str());
  EXPECT_EQ(ds.item(0).object, ds.item(1).object);
  EXPECT_NE(ds.item(1).object, ds.item(2).object);
  SplitOptions o;
  o.kind = SplitKind::object;
  o.folds = 2;
  for (int fold = 0; fold < 2; ++fold) {
    o.fold = fold;
    const auto s = make_split(ds, o);
    ASSERT_EQ(s.test.size(), 2u);
    EXPECT_EQ(ds.item(s.test[0]).object, ds.item(s.test[1]).object);
  }
}

TEST(CornellDataset, EmptyFolderIsAnError) {
  TempDir root;
  EXPECT_THROW(GraspDataset(DatasetKind::cornell, root.str()), Error);
  EXPECT_THROW(GraspDataset(DatasetKind::cornell, root / "missing"), Error);
  EXPECT_THROW(parse_dataset_kind("coco"), Error);
}

TEST(JacquardDataset, LoadsScaledGroundTruthAndTheFullFrame) {
  TempDir root;
  const std::string dir = root / "abc";
  fs::create_directories(dir);
  write_text(dir + "/0_abc_grasps.txt", "512;512;0;200;50\r\n300.7;100.2;45;80;20\r\n");
  cv::imwrite(dir + "/0_abc_perfect_depth.tiff", cv::Mat(1024, 1024, CV_32FC1, cv::Scalar(1.5)));
  cv::imwrite(dir + "/0_abc_RGB.png", cv::Mat(1024, 1024, CV_8UC3, cv::Scalar(5, 6, 7)));
  write_text(dir + "/1_abc_grasps.txt", "1;2;3\n");
  GraspDataset ds(DatasetKind::jacquard, root.str());
  ASSERT_EQ(ds.size(), 2u);
  EXPECT_EQ(ds.item(0).id, "0_abc");
  EXPECT_EQ(ds.item(0).object, "abc");
  const Example ex = ds.load(0);
  EXPECT_EQ(ex.crop.size, 1024);
  ASSERT_EQ(ex.gt.size(), 2u);
  // Centre 512 → 112 px; length 200 → 43.75 px; corners truncated to integers (rotate(0) as the reference).
  EXPECT_NEAR(ex.gt[0].center().row, 112, 1);
  EXPECT_NEAR(ex.gt[0].length(), 200 * 224 / 1024.0, 1.5);
  for (const auto& p : ex.gt[1].points) EXPECT_EQ(p.row, std::trunc(p.row));
  EXPECT_THROW(ds.load(1), Error);  // malformed line
}

TEST(Splits, NumpyLegacyShuffleMatchesKnownOutput) {
  // numpy.random.seed(0); numpy.random.permutation(10) → [2 8 4 9 1 6 7 3 0 5]
  const auto p = numpy_legacy_shuffled_range(10, 0);
  EXPECT_EQ(p, (std::vector<size_t>{2, 8, 4, 9, 1, 6, 7, 3, 0, 5}));
}

TEST(Splits, ImageWiseIsAReproduciblePartition) {
  TempDir root;
  for (int i = 0; i < 20; ++i) {
    char id[16];
    std::snprintf(id, sizeof id, "pcd%04d", 100 + i);
    write_text(root / (std::string(id) + "cpos.txt"), kRect);
  }
  GraspDataset ds(DatasetKind::cornell, root.str());
  SplitOptions o;
  o.kind = SplitKind::image;
  const auto a = make_split(ds, o), b = make_split(ds, o);
  EXPECT_EQ(a.test, b.test);
  EXPECT_EQ(a.train.size(), 18u);  // floor(0.9 · 20)
  EXPECT_EQ(a.test.size(), 2u);
  std::set<size_t> all(a.train.begin(), a.train.end());
  all.insert(a.test.begin(), a.test.end());
  EXPECT_EQ(all.size(), 20u);
  o.seed = 7;
  EXPECT_NE(make_split(ds, o).test, a.test);
  o.folds = 5;
  std::set<size_t> tested;
  for (int f = 0; f < 5; ++f) {
    o.fold = f;
    const auto s = make_split(ds, o);
    EXPECT_EQ(s.test.size(), 4u);
    tested.insert(s.test.begin(), s.test.end());
  }
  EXPECT_EQ(tested.size(), 20u);
  o.fold = 5;
  EXPECT_THROW(make_split(ds, o), Error);
  o.kind = SplitKind::all;
  EXPECT_EQ(make_split(ds, o).test.size(), 20u);
  // Without object ids a flat Cornell folder groups runs of 5 images: object-wise keeps runs together.
  o.kind = SplitKind::object;
  o.folds = 4;
  o.fold = 1;
  const auto s = make_split(ds, o);
  ASSERT_EQ(s.test.size(), 5u);
  for (size_t i : s.test) EXPECT_EQ(ds.item(i).object, ds.item(s.test[0]).object);
  EXPECT_THROW(parse_split_kind("random"), Error);
}

}  // namespace
}  // namespace grconv
