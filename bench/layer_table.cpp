// Prints the layers the int8 executor runs (quant::int8_graph(), walked through bench/layer_shapes.hpp) as
// one JSON object per line, for C = 16 and C = 32 (or the channel sizes given as arguments): the input of the
// static ARM cycle model (scripts/arm_estimate.sh), which must see the same shapes and MACs as the benchmarks.
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/layer_shapes.hpp"

int main(int argc, char** argv) {
  std::vector<int> channels;
  for (int i = 1; i < argc; ++i) {
    char* end = nullptr;
    const long c = std::strtol(argv[i], &end, 10);
    if (end == argv[i] || *end != '\0' || c < 1 || c > 1024) {
      std::fprintf(stderr, "bench_layer_table: '%s' is not a channel size (1..1024)\n", argv[i]);
      return 2;
    }
    channels.push_back(int(c));
  }
  if (channels.empty()) channels = {16, 32};
  for (const int c : channels)
    for (const auto& l : grconv::bench::int8_layers(c)) {
      std::printf(
          "{\"channels\": %d, \"name\": \"%s\", \"transposed\": %s, \"in_c\": %d, \"out_c\": %d, \"in_h\": %d, "
          "\"in_w\": %d, \"out_h\": %d, \"out_w\": %d, \"kernel\": %d, \"stride\": %d, \"residual_add\": %s, "
          "\"macs\": %lld}\n",
          c, l.name.c_str(), l.transposed ? "true" : "false", l.in_channels, l.out_channels, l.in_h, l.in_w, l.out_h,
          l.out_w, l.kernel, l.stride, l.residual_add ? "true" : "false", static_cast<long long>(l.macs));
    }
  return 0;
}
