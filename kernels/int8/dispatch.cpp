#include "kernels/int8/dispatch.hpp"

#include <stdexcept>
#include <string>

namespace grconv::kernels::int8 {
namespace {

// The ISAs of this build, slowest first: one row each. A row's CMake switch (GRCONV_HAVE_<ISA>) is on exactly
// when its conv_<isa>.cpp is compiled (kernels/CMakeLists.txt, cmake/GrconvTargets.cmake).
constexpr const Int8Kernels* kBuiltSets[] = {
    &scalar_kernels,
#if GRCONV_HAVE_AVX2
    &avx2_kernels,
#endif
#if GRCONV_HAVE_AVXVNNI
    &avxvnni_kernels,
#endif
#if GRCONV_HAVE_AVX512VNNI
    &avx512vnni_kernels,
#endif
#if GRCONV_HAVE_NEON
    &neon_kernels,       &neon_dotprod_kernels, &neon_i8mm_kernels,
#endif
};

constexpr size_t kIsaCount = sizeof(kAllIsas) / sizeof(kAllIsas[0]);

// Which sets this CPU runs, decided once at start-up (the first call) under the static's once-guard.
struct Registry {
  const Int8Kernels* sets[kIsaCount] = {};  // by Isa; null: not built or not supported by this CPU

  Registry() {
    for (const Int8Kernels* set : kBuiltSets)
      if (set->isa == Isa::scalar || isa_supported_by_cpu(set->isa)) sets[size_t(set->isa)] = set;
  }
};

const Registry& registry() {
  static const Registry r;  // thread-safe once-guard
  return r;
}

}  // namespace

std::span<const Int8Kernels* const> built_kernel_sets() { return kBuiltSets; }

bool int8_isa_registered(Isa isa) {
  for (const Int8Kernels* set : kBuiltSets)
    if (set->isa == isa) return true;
  return false;
}

const Int8Kernels& int8_kernels(Isa isa) {
  const size_t i = size_t(isa);
  if (i >= kIsaCount) throw std::invalid_argument("int8 kernels: unknown ISA");
  const Registry& r = registry();
  if (!r.sets[i]) {
    if (!isa_built(isa) || !int8_isa_registered(isa))
      throw std::invalid_argument(std::string("ISA ") + isa_name(isa) + " was not built");
    throw std::invalid_argument(std::string("ISA ") + isa_name(isa) + " is not supported by this CPU");
  }
  return *r.sets[i];
}

const Int8Kernels& int8_kernels(std::string_view request) { return int8_kernels(resolve_isa(request)); }

}  // namespace grconv::kernels::int8
