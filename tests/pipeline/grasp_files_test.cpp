// Ground-truth and depth file readers on fixture files written here, including every malformed case.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <opencv2/imgcodecs.hpp>

#include "model/runtime/io/grasp_files.hpp"
#include "pipeline_test_util.hpp"

namespace grconv {
namespace {

using testing::TempDir;
using testing::write_text;

TEST(CornellGrasps, ParsesRoundsHalfToEvenAndSkipsNanRectangles) {
  GRCONV_REQUIRE_SHARED(testing::reference_case("cornell_parse_case.json"));
  const auto ref = testing::read_json(testing::shared_path(testing::reference_case("cornell_parse_case.json")));
  const auto c = parse_cornell_grasps(ref.at("file_text").get<std::string>(), "case.txt");
  ASSERT_EQ(c.rects.size(), ref.at("rects_points_row_col").size());
  for (size_t i = 0; i < c.rects.size(); ++i) {
    for (size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(c.rects[i].points[k].row, ref["rects_points_row_col"][i][k][0].get<double>());
      EXPECT_EQ(c.rects[i].points[k].col, ref["rects_points_row_col"][i][k][1].get<double>());
    }
    EXPECT_NEAR(c.rects[i].angle(), ref["angle"][i].get<double>(), 1e-15);
    EXPECT_NEAR(c.rects[i].length(), ref["length"][i].get<double>(), 1e-12);
    EXPECT_NEAR(c.rects[i].width(), ref["width"][i].get<double>(), 1e-12);
    EXPECT_EQ(c.rects[i].center().row, ref["center"][i][0].get<int64_t>());
    EXPECT_EQ(c.rects[i].center().col, ref["center"][i][1].get<int64_t>());
  }
  EXPECT_EQ(rectangles_center(c.rects).row, ref["grs_center"][0].get<int64_t>());
  EXPECT_EQ(rectangles_center(c.rects).col, ref["grs_center"][1].get<int64_t>());
  // The NaN group (lines 5..8) is reported at its line.
  ASSERT_EQ(c.problems.size(), 1u);
  EXPECT_EQ(c.problems[0].line, 5);
  EXPECT_NE(c.problems[0].to_string().find("case.txt:5"), std::string::npos);
}

TEST(CornellGrasps, HandlesCrlfAndHalfToEven) {
  const auto c = parse_cornell_grasps("0.5 1.5\r\n2.5 3.5\r\n10 10\r\n11 11\r\n", "f");
  ASSERT_EQ(c.rects.size(), 1u);
  EXPECT_TRUE(c.problems.empty());
  EXPECT_EQ(c.rects[0].points[0].row, 2);  // round(1.5) = 2
  EXPECT_EQ(c.rects[0].points[0].col, 0);  // round(0.5) = 0
  EXPECT_EQ(c.rects[0].points[1].row, 4);  // round(3.5) = 4
  EXPECT_EQ(c.rects[0].points[1].col, 2);  // round(2.5) = 2
}

TEST(CornellGrasps, ReportsEveryMalformedCaseWithFileAndLine) {
  TempDir dir;
  struct Case {
    std::string text;
    int line;
    std::string needle;
    size_t rects;
  };
  const Case cases[] = {
      {"", 0, "empty file", 0},
      {"\n\n", 0, "empty file", 0},
      {"1 2\n3 4\n5 6\n7 8\n9 10\n11 12\n", 5, "odd number", 1},            // 6 lines: a trailing half rectangle
      {"1 2\n3 4\n5 6\n", 1, "odd number", 0},                              // 3 lines only
      {"1 2\nNaN NaN\n5 6\n7 8\n", 2, "NaN", 0},                            // NaN corner
      {"1 2\n3 inf\n5 6\n7 8\n", 2, "NaN", 0},                              // infinite corner
      {"1 2\n3 4 5\n5 6\n7 8\n", 2, "number pair", 0},                      // three numbers
      {"1 2\nabc 4\n5 6\n7 8\n1 2\n3 4\n5 6\n7 8\n", 2, "number pair", 1},  // text; the next group still counts
  };
  for (const auto& c : cases) {
    const std::string path = dir / "pcd0100cpos.txt";
    write_text(path, c.text);
    const auto content = read_cornell_grasps(path);
    ASSERT_FALSE(content.problems.empty()) << c.text;
    EXPECT_EQ(content.problems[0].line, c.line) << c.text;
    EXPECT_EQ(content.problems[0].file, path);
    EXPECT_NE(content.problems[0].message.find(c.needle), std::string::npos) << content.problems[0].message;
    EXPECT_EQ(content.rects.size(), c.rects) << c.text;
  }
  EXPECT_THROW(read_cornell_grasps(dir / "missing.txt"), Error);
}

TEST(JacquardGrasps, ParsesScalesAndFlipsTheAngle) {
  const double s = 224.0 / 1024.0;
  const auto c = parse_jacquard_grasps("512;256;90;100;40\r\n100.5;200.25;-30;50;20\r\n", "g.txt", s);
  ASSERT_TRUE(c.problems.empty());
  ASSERT_EQ(c.rects.size(), 2u);
  // θ = 90° → angle −π/2: the closing axis is vertical; centre (row 256, col 512) scaled.
  const GraspRectangle& r = c.rects[0];
  EXPECT_NEAR((r.points[0].row + r.points[2].row) / 2, 256 * s, 1e-9);
  EXPECT_NEAR((r.points[0].col + r.points[2].col) / 2, 512 * s, 1e-9);
  EXPECT_NEAR(r.length(), 100 * s, 1e-9);
  EXPECT_NEAR(r.width(), 40 * s, 1e-9);
  EXPECT_NEAR(std::abs(r.angle()), std::numbers::pi / 2, 1e-9);
  EXPECT_NEAR(c.rects[1].angle(), 30 * std::numbers::pi / 180, 1e-9);
}

TEST(JacquardGrasps, ReportsMalformedLines) {
  TempDir dir;
  const std::string path = dir / "0_x_grasps.txt";
  write_text(path, "1;2;3;4;5\n1;2;3;4\n1;2;nan;4;5\n\n1;2;3;4;5;6\nx;2;3;4;5\n1;2;3;4;5\n");
  const auto c = read_jacquard_grasps(path, 1.0);
  EXPECT_EQ(c.rects.size(), 2u);
  ASSERT_EQ(c.problems.size(), 5u);
  EXPECT_EQ(c.problems[0].line, 2);  // 4 fields
  EXPECT_EQ(c.problems[1].line, 3);  // NaN
  EXPECT_EQ(c.problems[2].line, 4);  // empty line
  EXPECT_EQ(c.problems[3].line, 5);  // 6 fields
  EXPECT_EQ(c.problems[4].line, 6);  // not a number
  write_text(path, "");
  EXPECT_EQ(read_jacquard_grasps(path, 1.0).problems.at(0).message.find("empty"), 0u);
}

TEST(CornellPointCloud, DepthIsTheEuclideanDistanceInMetresThenInpainted) {
  TempDir dir;
  const std::string path = dir / "pcd0100.txt";
  std::string text =
      "# .PCD v.7 - Point Cloud Data file format\nFIELDS x y z rgb index\nSIZE 4 4 4 4 4\nTYPE F F F F U\n"
      "COUNT 1 1 1 1 1\nWIDTH 5\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 5\nDATA ascii\n";
  // A 4×6 image fully covered except pixel index 7 (row 1, col 1).
  for (int i = 0; i < 24; ++i)
    if (i != 7) text += "300 400 " + std::to_string(1200 + i) + " 0 " + std::to_string(i) + "\n";
  write_text(path, text);
  const cv::Mat raw = read_cornell_pcd_depth(path, 4, 6, false);
  ASSERT_EQ(raw.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(raw.at<float>(0, 0), float(std::sqrt(300.0 * 300 + 400.0 * 400 + 1200.0 * 1200) / 1000.0));
  EXPECT_EQ(raw.at<float>(1, 1), 0.0f);
  const cv::Mat filled = read_cornell_pcd_depth(path, 4, 6, true);
  EXPECT_GT(filled.at<float>(1, 1), 1.2f);
  EXPECT_LT(filled.at<float>(1, 1), 1.35f);
  EXPECT_EQ(filled.at<float>(0, 0), raw.at<float>(0, 0));
  write_text(path, text + "1 2 3 0 99999\n");
  EXPECT_THROW(read_cornell_pcd_depth(path, 4, 6), Error);  // index outside the image
  write_text(path, text + "1 2 3 0 1.5\n");
  EXPECT_THROW(read_cornell_pcd_depth(path, 4, 6), Error);  // bad index
  write_text(path, "# header only\n");
  EXPECT_THROW(read_cornell_pcd_depth(path, 4, 6), Error);
}

TEST(ImageFiles, ReadDepthTiffAndRgbPngOrDescribeTheProblem) {
  TempDir dir;
  cv::Mat d(3, 4, CV_32FC1, cv::Scalar(0.7));
  ASSERT_TRUE(cv::imwrite(dir / "d.tiff", d));
  EXPECT_FLOAT_EQ(read_depth_tiff(dir / "d.tiff").at<float>(2, 3), 0.7f);
  cv::Mat bgr(2, 2, CV_8UC3, cv::Scalar(10, 20, 30));  // B, G, R
  ASSERT_TRUE(cv::imwrite(dir / "r.png", bgr));
  EXPECT_EQ(read_rgb_image(dir / "r.png").at<cv::Vec3b>(0, 0), cv::Vec3b(30, 20, 10));  // R, G, B
  EXPECT_THROW(read_depth_tiff(dir / "r.png"), Error);                                  // not float32
  EXPECT_THROW(read_depth_tiff(dir / "none.tiff"), Error);
  write_text(dir / "bad.png", "not a png");
  EXPECT_THROW(read_rgb_image(dir / "bad.png"), Error);
}

}  // namespace
}  // namespace grconv
