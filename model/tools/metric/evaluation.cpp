#include "model/tools/metric/evaluation.hpp"

#include "model/base/error.hpp"
#include "model/tools/metric/rectangle_metric.hpp"

namespace grconv {

EvalSummary evaluate_dataset(Network& network, const GraspDataset& dataset, const std::vector<size_t>& indices,
                             const EvalOptions& options, const EvalProgress& progress) {
  const int s = dataset.output_size();
  PreprocessOptions pre;
  pre.mode = input_mode_for_channels(network.arch().input_channels);
  pre.output_size = s;
  Preprocessor preprocessor(pre);
  DecodeOptions dopt;
  dopt.mode = options.decode;
  dopt.max_grasps = options.grasps;
  dopt.width_scale = options.width_scale;
  GraspDecoder decoder(dopt, s, s);
  Tensor input;
  NetworkOutputs outputs;
  EvalSummary summary;
  for (size_t k = 0; k < indices.size(); ++k) {
    const size_t i = indices[k];
    ImageResult r;
    EvalImageContext context;
    Example ex;
    r.index = i;
    r.id = dataset.item(i).id;
    r.grasp_file = dataset.item(i).grasp_path;
    try {
      ex = dataset.load(i, options.strict_ground_truth);
      r.crop = ex.crop;
      r.n_gt = int(ex.gt.size());
      preprocessor.run(ex.frame, ex.crop, input);
      network.run(input, outputs);
      decoder.decode(outputs, r.detections);
      const MatchResult m = match_detections(r.detections, ex.gt, options.iou_threshold);
      r.success = m.success;
      r.best_iou = m.best_iou;
      ++summary.n;
      summary.correct += r.success ? 1 : 0;
      context = {&ex, &decoder};
    } catch (const Error& e) {
      r.skipped = true;
      r.skip_reason = e.what();
      ++summary.skipped;
    }
    summary.images.push_back(r);
    if (progress) progress(k + 1, indices.size(), summary.images.back(), context);
  }
  summary.success_rate = summary.n ? double(summary.correct) / double(summary.n) : 0.0;
  return summary;
}

}  // namespace grconv
