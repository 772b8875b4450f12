#include "model/tools/quant/compare.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "model/base/error.hpp"

namespace grconv::quant {
namespace {

MapError map_error(const Tensor& a, const Tensor& b) {
  if (a.data.size() != b.data.size() || a.data.empty()) throw Error("compare: maps differ in size");
  MapError e;
  double sum = 0;
  for (size_t i = 0; i < a.data.size(); ++i) {
    const double d = std::fabs(double(a.data[i]) - double(b.data[i]));
    e.max_abs = std::max(e.max_abs, d);
    sum += d;
  }
  e.mean_abs = sum / double(a.data.size());
  return e;
}

double correlation(const Tensor& a, const Tensor& b) {
  const size_t n = a.data.size();
  double ma = 0, mb = 0;
  for (size_t i = 0; i < n; ++i) ma += a.data[i], mb += b.data[i];
  ma /= double(n), mb /= double(n);
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; ++i) {
    const double da = a.data[i] - ma, db = b.data[i] - mb;
    sab += da * db, saa += da * da, sbb += db * db;
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : (saa == sbb ? 1.0 : 0.0);
}

void merge(MapError& worst, const MapError& e, int frames) {
  worst.max_abs = std::max(worst.max_abs, e.max_abs);
  worst.mean_abs += (e.mean_abs - worst.mean_abs) / frames;  // running mean
}

}  // namespace

OutputComparison compare_outputs(const NetworkOutputs& reference, const NetworkOutputs& test) {
  OutputComparison c;
  c.pos = map_error(reference.pos, test.pos);
  c.cos = map_error(reference.cos, test.cos);
  c.sin = map_error(reference.sin, test.sin);
  c.width = map_error(reference.width, test.width);
  c.q_correlation = correlation(reference.pos, test.pos);
  return c;
}

GraspAgreement compare_grasps(const Grasp& reference, const Grasp& test) {
  GraspAgreement g;
  g.position_px = std::hypot(double(reference.row - test.row), double(reference.col - test.col));
  double d = std::fmod(std::fabs(double(reference.angle) - double(test.angle)), std::numbers::pi);
  d = std::min(d, std::numbers::pi - d);
  g.angle_deg = d * 180.0 / std::numbers::pi;
  g.width_rel = reference.length > 0 ? std::fabs(double(reference.length) - double(test.length)) / reference.length
                                     : std::fabs(double(test.length));
  return g;
}

bool angle_straddles_wrap(const NetworkOutputs& maps, int row, int col, int radius) {
  const int h = int(maps.cos.dim(0)), w = int(maps.cos.dim(1));
  int above = 0, below = 0, total = 0;
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const size_t at = size_t(std::clamp(row + dy, 0, h - 1)) * size_t(w) + size_t(std::clamp(col + dx, 0, w - 1));
      const double angle = 0.5 * std::atan2(double(maps.sin.data[at]), double(maps.cos.data[at]));
      above += angle > std::numbers::pi / 4;
      below += angle < -std::numbers::pi / 4;
      ++total;
    }
  return above * 10 >= total && below * 10 >= total;
}

void ComparisonSummary::add(const OutputComparison& c) {
  ++frames;
  merge(worst.pos, c.pos, frames);
  merge(worst.cos, c.cos, frames);
  merge(worst.sin, c.sin, frames);
  merge(worst.width, c.width, frames);
  worst.q_correlation = frames == 1 ? c.q_correlation : std::min(worst.q_correlation, c.q_correlation);
  mean_q_correlation += (c.q_correlation - mean_q_correlation) / frames;
}

std::string ComparisonSummary::table() const {
  std::string s = "| map | max abs error | mean abs error |\n|---|---|---|\n";
  char line[160];
  const std::pair<const char*, const MapError*> rows[] = {
      {"pos (Q)", &worst.pos}, {"cos", &worst.cos}, {"sin", &worst.sin}, {"width", &worst.width}};
  for (const auto& [name, e] : rows) {
    std::snprintf(line, sizeof line, "| %s | %.4f | %.5f |\n", name, e->max_abs, e->mean_abs);
    s += line;
  }
  std::snprintf(line, sizeof line, "\nQ-map correlation: min %.5f, mean %.5f over %d frame(s)\n", worst.q_correlation,
                mean_q_correlation, frames);
  return s + line;
}

}  // namespace grconv::quant
