// Rectangle geometry, pixel rasterisation and the IoU metric against hand-computed and reference cases.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "model/tools/dataset/grasp_maps.hpp"
#include "model/tools/metric/polygon_raster.hpp"
#include "model/tools/metric/rectangle_metric.hpp"
#include "pipeline_test_util.hpp"

namespace grconv {
namespace {

using testing::read_json;
using testing::reference_case;
using testing::shared_path;

GraspRectangle rect(std::initializer_list<std::pair<double, double>> pts) {
  GraspRectangle r;
  size_t i = 0;
  for (auto [row, col] : pts) r.points[i++] = Point2{row, col};
  return r;
}

TEST(PyMod, IsFloorModuloNotFmod) {
  EXPECT_DOUBLE_EQ(py_mod(-1.0, std::numbers::pi), std::numbers::pi - 1.0);
  EXPECT_DOUBLE_EQ(py_mod(1.0, std::numbers::pi), 1.0);
  EXPECT_DOUBLE_EQ(py_mod(-2 * std::numbers::pi, std::numbers::pi), 0.0);
  EXPECT_DOUBLE_EQ(py_mod(-4.0, std::numbers::pi), 2 * std::numbers::pi - 4.0);  // where fmod gives -0.858
  EXPECT_DOUBLE_EQ(py_mod(1.0, -std::numbers::pi), 1.0 - std::numbers::pi);      // the divisor's sign, as Python
}

TEST(Rasterise, IncludesEdgesAndVertices) {
  // Corners (0,0),(0,4),(4,4),(4,0) → 5×5 = 25 pixels (docs/pipeline.md).
  std::vector<PixelRun> runs;
  rasterise_quad(rect({{0, 0}, {0, 4}, {4, 4}, {4, 0}}).points, -1, -1, runs);
  EXPECT_EQ(pixel_count(runs), 25);
  EXPECT_EQ(point_in_quad(rect({{0, 0}, {0, 4}, {4, 4}, {4, 0}}).points, 0, 0), PointPosition::vertex);
  EXPECT_EQ(point_in_quad(rect({{0, 0}, {0, 4}, {4, 4}, {4, 0}}).points, 2, 4), PointPosition::edge);
  EXPECT_EQ(point_in_quad(rect({{0, 0}, {0, 4}, {4, 4}, {4, 0}}).points, 2, 2), PointPosition::inside);
  EXPECT_EQ(point_in_quad(rect({{0, 0}, {0, 4}, {4, 4}, {4, 0}}).points, 2, 5), PointPosition::outside);
  // Fractional corners: pixel centres inside [0.5, 3.5]² are rows/cols 1..3.
  rasterise_quad(rect({{0.5, 0.5}, {0.5, 3.5}, {3.5, 3.5}, {3.5, 0.5}}).points, -1, -1, runs);
  EXPECT_EQ(pixel_count(runs), 9);
  // Negative coordinates are clipped to 0; a shape clips the maximum.
  rasterise_quad(rect({{-3, -3}, {-3, 2}, {2, 2}, {2, -3}}).points, -1, -1, runs);
  EXPECT_EQ(pixel_count(runs), 9);
  rasterise_quad(rect({{0, 0}, {0, 9}, {9, 9}, {9, 0}}).points, 5, 3, runs);
  EXPECT_EQ(pixel_count(runs), 15);
}

TEST(RectangleIou, HandComputedCases) {
  const GraspRectangle a = rect({{0, 0}, {0, 9}, {9, 9}, {9, 0}});    // 100 px, angle 0
  const GraspRectangle b = rect({{0, 5}, {0, 14}, {9, 14}, {9, 5}});  // shifted 5 cols: overlap 10×5 = 50
  EXPECT_DOUBLE_EQ(rectangle_iou(a, a), 1.0);
  EXPECT_DOUBLE_EQ(rectangle_iou(a, b), 50.0 / 150.0);
  // Angle gate: 30° difference passes, a little more gives 0 regardless of overlap.
  const GraspRectangle r30 = rectangle_from_grasp(4.5, 4.5, std::numbers::pi / 6, 9, 9);
  const GraspRectangle r31 = rectangle_from_grasp(4.5, 4.5, std::numbers::pi / 6 + 0.01, 9, 9);
  EXPECT_GT(rectangle_iou(a, r30), 0.0);
  EXPECT_EQ(rectangle_iou(a, r31), 0.0);
  // Modulo π: 179° and −1° are 0° apart... and 89° vs −89° are 2° apart.
  const GraspRectangle p89 = rectangle_from_grasp(50, 50, 89 * std::numbers::pi / 180, 40, 10);
  const GraspRectangle m89 = rectangle_from_grasp(50, 50, -89 * std::numbers::pi / 180, 40, 10);
  EXPECT_GT(rectangle_iou(p89, m89), 0.5);
  // An empty polygon (all corners negative) gives 0.
  EXPECT_EQ(rectangle_iou(rect({{-9, -9}, {-9, -5}, {-5, -5}, {-5, -9}}), a), 0.0);
}

TEST(RectangleIou, MatchesTheReferenceCases) {
  GRCONV_REQUIRE_SHARED(reference_case("iou_cases_dev.json"));
  const auto cases = read_json(shared_path(reference_case("iou_cases_dev.json"))).at("cases");
  ASSERT_FALSE(cases.empty());
  int n = 0;
  for (const auto& c : cases) {
    const auto& g = c.at("pred_grasp");
    const GraspRectangle pred = rectangle_from_grasp(g.at("center_row_col")[0], g.at("center_row_col")[1],
                                                     g.at("angle_rad"), g.at("length"), g.at("width"));
    GraspRectangle gt;
    for (int k = 0; k < 4; ++k) {
      gt.points[size_t(k)] = Point2{c.at("gt_rect_points_row_col")[k][0].get<double>(),
                                    c.at("gt_rect_points_row_col")[k][1].get<double>()};
      EXPECT_NEAR(pred.points[size_t(k)].row, c.at("pred_rect_points_row_col")[k][0].get<double>(), 1e-9);
      EXPECT_NEAR(pred.points[size_t(k)].col, c.at("pred_rect_points_row_col")[k][1].get<double>(), 1e-9);
    }
    EXPECT_NEAR(pred.angle(), c.at("pred_rect_angle").get<double>(), 1e-12);
    EXPECT_NEAR(gt.angle(), c.at("gt_rect_angle").get<double>(), 1e-12);
    const double iou = rectangle_iou(pred, gt);
    EXPECT_DOUBLE_EQ(iou, c.at("iou").get<double>()) << "case " << n;
    EXPECT_EQ(iou > 0.25, c.at("match_at_0p25").get<bool>()) << "case " << n;
    ++n;
  }
  std::printf("checked %d reference IoU cases\n", n);
}

TEST(MatchDetections, SucceedsWhenAnyDetectionMatches) {
  GraspRectangles gt = {rectangle_from_grasp(100, 100, 0.0, 40, 20)};
  Grasp good{100, 101, 0.05f, 40, 20, 0.9f}, bad{30, 30, 0.0f, 40, 20, 0.95f};
  EXPECT_FALSE(match_detections({bad}, gt).success);
  const auto m = match_detections({bad, good}, gt);
  EXPECT_TRUE(m.success);
  EXPECT_EQ(m.best_index, 1);
  EXPECT_FALSE(match_detections({}, gt).success);
  EXPECT_EQ(max_iou(good, {}), 0.0);
}

TEST(GraspRectangle, PropertiesAndTransformsFollowTheReference) {
  GraspRectangle r = rect({{320, 254}, {324, 309}, {292, 307}, {286, 252}});  // cornell_parse_case rect 0
  EXPECT_NEAR(r.angle(), -0.07259945373049459, 1e-15);
  EXPECT_NEAR(r.length(), 55.14526271584895, 1e-12);
  EXPECT_NEAR(r.width(), 32.0624390837628, 1e-12);
  EXPECT_EQ(r.center(), (PixelIndex{305, 280}));
  GraspRectangles rs = {rect({{1.9, -1.9}, {2.5, 3.7}, {0, 0}, {0, 0}})};
  zoom_rectangles(rs, 1.0, 112, 112);  // astype(int): truncation toward zero
  EXPECT_EQ(rs[0].points[0].row, 1);
  EXPECT_EQ(rs[0].points[0].col, -1);
  rs = {rect({{10, 0}, {0, 0}, {0, 0}, {0, 0}})};
  rotate_rectangles(rs, std::numbers::pi / 2, 0, 0);  // row' = cos·r − sin·c ... = (0, 10) rotated
  EXPECT_EQ(rs[0].points[0].row, 0);
  EXPECT_EQ(rs[0].points[0].col, 10);
  EXPECT_THROW(rectangles_center({}), Error);
}

TEST(GraspMaps, MatchTheReferenceDrawCase) {
  GRCONV_REQUIRE_SHARED(reference_case("draw_case.npz"));
  auto npz = read_npz(shared_path(reference_case("draw_case.npz")));
  const auto pts = testing::to_doubles(npz.at("rects_points_row_col"));
  GraspRectangles rects(npz.at("rects_points_row_col").shape[0]);
  for (size_t i = 0; i < rects.size(); ++i)
    for (size_t k = 0; k < 4; ++k) rects[i].points[k] = Point2{pts[i * 8 + k * 2], pts[i * 8 + k * 2 + 1]};
  Tensor pos, ang, width;
  draw_grasp_maps(rects, 224, 224, pos, ang, width);
  const auto e_pos = testing::to_doubles(npz.at("pos")), e_ang = testing::to_doubles(npz.at("ang")),
             e_w = testing::to_doubles(npz.at("width_raw"));
  size_t painted = 0;
  for (size_t i = 0; i < e_pos.size(); ++i) {
    ASSERT_EQ(pos.data[i], float(e_pos[i])) << "pixel " << i / 224 << "," << i % 224;
    ASSERT_EQ(ang.data[i], float(e_ang[i]));
    ASSERT_EQ(width.data[i], float(e_w[i]));
    painted += e_pos[i] > 0;
  }
  EXPECT_GT(painted, 100u);
  GraspTargets t;
  grasp_training_targets(rects, 224, t);
  const auto e_cos = testing::to_doubles(npz.at("cos_target")), e_sin = testing::to_doubles(npz.at("sin_target")),
             e_wt = testing::to_doubles(npz.at("width_target"));
  for (size_t i = 0; i < e_pos.size(); ++i) {
    ASSERT_EQ(t.cos.data[i], float(e_cos[i]));
    ASSERT_EQ(t.sin.data[i], float(e_sin[i]));
    ASSERT_EQ(t.width.data[i], float(e_wt[i]));
  }
}

TEST(GraspMaps, LaterRectanglesOverwriteEarlierOnes) {
  GraspRectangles rects = {rectangle_from_grasp(50, 50, 0.0, 60, 20), rectangle_from_grasp(50, 50, 0.5, 30, 10)};
  Tensor pos, ang, width;
  draw_grasp_maps(rects, 100, 100, pos, ang, width);
  EXPECT_EQ(pos.data[50 * 100 + 50], 1.0f);
  EXPECT_NEAR(ang.data[50 * 100 + 50], rects[1].angle(), 1e-6);
  EXPECT_NEAR(width.data[50 * 100 + 50], rects[1].length(), 1e-4);
  EXPECT_EQ(pos.data[0], 0.0f);
}

}  // namespace
}  // namespace grconv
