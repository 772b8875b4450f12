#pragma once
// What a trained model was trained on, for its metadata: one entry per folder of the images used, with where
// the folder's files really are (training layouts are often folders of links: the same real frames five
// times beside synthetic scenes), how many images, the first and last id, and a CRC-32 of the grasp label
// files (so a changed label shows). `grconv info MODEL` prints it under training.data.
#include <cstddef>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/runtime/io/grasp_dataset.hpp"

namespace grconv {

// indices: the images of `dataset` that were used (the training or validation split), in any order.
nlohmann::json dataset_record(const GraspDataset& dataset, const std::vector<size_t>& indices);

}  // namespace grconv
