#pragma once
// PyTorch checkpoints read natively, without Python and without running any pickled code:
//  - legacy torch.save (before 1.6): magic / protocol / sys_info / object / storage-key pickles, then the raw
//    storages (u64 LE element count + data each);
//  - zip torch.save (1.6 and later): <folder>/data.pkl + <folder>/data/<key> (+ version, byteorder).
// The object may be a full nn.Module (its _modules are walked for _parameters and _buffers) or a state_dict
// (an OrderedDict of tensors), optionally wrapped in a dict under "state_dict" / "model_state_dict" / "model".
#include <map>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "model/base/tensor.hpp"
#include "model/tools/import/pickle.hpp"

namespace grconv {

struct TorchCheckpoint {
  std::string container;                              // "pytorch-legacy" or "pytorch-zip"
  std::string content;                                // "module <class>" or "state_dict"
  std::map<std::string, Tensor> tensors;              // float32 state_dict entries, contiguous C order
  std::vector<std::string> skipped;                   // entries deliberately not imported (*.num_batches_tracked)
  nlohmann::json details = nlohmann::json::object();  // container facts kept as provenance
};

// The only globals a checkpoint may reference (docs/model-format.md lists them).
std::span<const pickle::AllowedGlobal> torch_checkpoint_allowlist();

// Every problem (not a checkpoint, refused global, truncation, bad storage reference, unsupported dtype...)
// throws grconv::Error naming it; `what` names the source.
TorchCheckpoint parse_torch_checkpoint(std::span<const uint8_t> bytes, const std::string& what);
TorchCheckpoint read_torch_checkpoint(const std::string& path);

}  // namespace grconv
