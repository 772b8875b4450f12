// The benchmarks' layer shapes come from the model's tables: the same layers in the same order as
// layer_table() (the four heads as one) and quant::int8_graph(), with the sizes and MACs of the network.
#include <gtest/gtest.h>

#include <algorithm>
#include <iterator>
#include <string>
#include <vector>

#include "bench/layer_shapes.hpp"
#include "model/runtime/graph/architecture.hpp"
#include "model/runtime/quant/quantized_model.hpp"

namespace grconv::bench {
namespace {

Architecture arch_of(int c, int n) {
  Architecture a;
  a.channels = c, a.input_channels = n;
  return a;
}

TEST(LayerShapes, FollowTheModelsLayerTable) {
  for (int c : {16, 32})
    for (int n : {1, 4}) {
      std::vector<std::string> want;
      for (const auto& s : layer_table(arch_of(c, n)))
        if (std::find(std::begin(kHeadNames), std::end(kHeadNames), s.name) == std::end(kHeadNames))
          want.push_back(s.name);
      want.push_back("heads");  // the four 1-channel heads: one layer
      std::vector<std::string> got;
      for (const auto& l : grconv_layers(c, n)) got.push_back(l.name);
      EXPECT_EQ(got, want) << "C=" << c << " n=" << n;
      const auto layers = grconv_layers(c, n);
      EXPECT_EQ(layers.front().in_channels, n);
      EXPECT_EQ(layers.back().out_channels, 4);
      EXPECT_EQ(layers.back().in_h, 225);  // conv6's output
      EXPECT_EQ(layers.back().out_h, 224);
    }
}

TEST(LayerShapes, Int8LayersFollowTheInt8Graph) {
  const auto graph = quant::int8_graph(arch_of(32, 4));
  const auto layers = int8_layers(32, 4);
  ASSERT_EQ(layers.size(), graph.size());
  for (size_t i = 0; i < graph.size(); ++i) {
    EXPECT_EQ(layers[i].name, graph[i].name);
    EXPECT_EQ(layers[i].kernel, graph[i].kernel) << graph[i].name;
    EXPECT_EQ(layers[i].residual_add, !graph[i].residual.empty()) << graph[i].name;
  }
  const LayerShape& heads = layers.back();  // conv6 ∘ heads: 10×10, padding 4, over conv5's 225×225
  EXPECT_EQ(heads.name, "heads");
  EXPECT_EQ(heads.kernel, 10);
  EXPECT_EQ(heads.in_h, 225);
  EXPECT_EQ(heads.out_h, 224);
  EXPECT_EQ(heads.macs, int64_t{224} * 224 * 4 * 32 * 100);
}

TEST(LayerShapes, NetworkMacs) {
  // C = 32, RGB-D, 224×224: 10.93 GMAC as specified, 7.43 GMAC executed in int8 (conv6 ∘ heads composed).
  EXPECT_EQ(network_macs(32), int64_t{10928983040});
  EXPECT_EQ(int8_executed_macs(32), int64_t{7429040128});
  int64_t conv6 = 0, heads = 0;
  for (const auto& l : grconv_layers(32)) {
    if (l.name == "conv6") conv6 = l.macs;
    if (l.name == "heads") heads = l.macs;
  }
  EXPECT_EQ(int8_executed_macs(32), network_macs(32) - conv6 - heads + int64_t{224} * 224 * 4 * 32 * 100);
}

}  // namespace
}  // namespace grconv::bench
