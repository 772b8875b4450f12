#pragma once
// How close two executors' outputs are: per-map max / mean absolute error, the Q-map correlation, and the
// agreement of the decoded top grasps (position, angle modulo π, width). Used by `grconv quantize --eval`
// and the int8 acceptance tests.
#include <string>

#include "model/runtime/decode/grasp.hpp"
#include "model/runtime/graph/float_model.hpp"

namespace grconv::quant {

struct MapError {
  double max_abs = 0, mean_abs = 0;
};

struct OutputComparison {
  MapError pos, cos, sin, width;
  double q_correlation = 0;  // Pearson correlation of the raw pos maps
};

OutputComparison compare_outputs(const NetworkOutputs& reference, const NetworkOutputs& test);

struct GraspAgreement {
  double position_px = 0;  // Euclidean distance of the centres
  double angle_deg = 0;    // |Δθ| modulo 180°, in [0, 90]
  double width_rel = 0;    // |Δlength| / reference length
  bool within(double max_px, double max_deg, double max_width_rel) const {
    return position_px <= max_px && angle_deg <= max_deg && width_rel <= max_width_rel;
  }
};

GraspAgreement compare_grasps(const Grasp& reference, const Grasp& test);

// True when the raw angle ½·atan2(sin, cos) around (row, col) (the window the σ = 2 angle blur reads,
// radius 8) holds both angles above +45° and below −45° (each ≥ 10 % of the window): there the reference
// ("parity") decoder averages across the ±90° wrap and the blurred angle is ill-conditioned — any change in
// the sign of sin flips it by tens of degrees. Angle agreement is then judged with the corrected decoder.
bool angle_straddles_wrap(const NetworkOutputs& maps, int row, int col, int radius = 8);

// Accumulates comparisons over frames (max of maxima, mean of means, min and mean correlation).
struct ComparisonSummary {
  int frames = 0;
  OutputComparison worst;  // max_abs: max over frames; mean_abs: mean over frames; q_correlation: minimum
  double mean_q_correlation = 0;
  void add(const OutputComparison& c);
  std::string table() const;  // a Markdown table, one row per map
};

}  // namespace grconv::quant
