#include "kernels/int8/dispatch.hpp"

#include <stdexcept>
#include <string>

// Which ISA registration files exist in this tree (see dispatch.hpp). Each needs its CMake switch too.
#if defined(GRCONV_HAVE_AVX2) && __has_include("kernels/int8/register_avx2.cpp")
#define GRCONV_INT8_AVX2 1
#endif
#if defined(GRCONV_HAVE_AVXVNNI) && __has_include("kernels/int8/register_avxvnni.cpp")
#define GRCONV_INT8_AVXVNNI 1
#endif
#if defined(GRCONV_HAVE_AVX512VNNI) && __has_include("kernels/int8/register_avx512vnni.cpp")
#define GRCONV_INT8_AVX512VNNI 1
#endif
#if defined(__aarch64__) && __has_include("kernels/int8/register_neon.cpp")
#define GRCONV_INT8_NEON 1
#endif
#if defined(__aarch64__) && __has_include("kernels/int8/register_neon_dotprod.cpp")
#define GRCONV_INT8_NEON_DOTPROD 1
#endif
#if defined(__aarch64__) && __has_include("kernels/int8/register_neon_i8mm.cpp")
#define GRCONV_INT8_NEON_I8MM 1
#endif

namespace grconv::kernels::int8 {
namespace {

Int8Kernels scalar_table() {
  Int8Kernels t;
  t.isa = Isa::scalar;
  t.conv = {"conv_u8s8__scalar", ref_packed_size, ref_pack, ref_scratch_size, conv_ref};
  t.conv_transpose = {"conv_transpose_u8s8__scalar", ref_packed_size, ref_pack, ref_scratch_size,
                      conv_transpose_ref};
  t.heads = {"heads_u8s8_f32__scalar", ref_packed_size, ref_pack, ref_scratch_size, heads_ref};
  t.quantize_input = quantize_input_ref;
  t.quantize_input_name = "quantize_input__scalar";
  return t;
}

constexpr size_t kIsaCount = sizeof(kAllIsas) / sizeof(kAllIsas[0]);

struct Registry {
  Int8Kernels tables[kIsaCount];
  bool available[kIsaCount] = {};

  Registry() {
    tables[size_t(Isa::scalar)] = scalar_table();
    available[size_t(Isa::scalar)] = true;
    add(Isa::avx2, Isa::scalar);
    add(Isa::avxvnni, Isa::avx2);
    add(Isa::avx512vnni, Isa::avx2);
    add(Isa::neon, Isa::scalar);
    add(Isa::neon_dotprod, Isa::neon);
    add(Isa::neon_i8mm, Isa::neon_dotprod);
  }

  void add(Isa isa, Isa parent) {
    if (!isa_built(isa) || !isa_supported_by_cpu(isa)) return;
    Int8Kernels t = available[size_t(parent)] ? tables[size_t(parent)] : tables[size_t(Isa::scalar)];
    t.isa = isa;
    switch (isa) {
#if GRCONV_INT8_AVX2
      case Isa::avx2: register_avx2_kernels(t); break;
#endif
#if GRCONV_INT8_AVXVNNI
      case Isa::avxvnni: register_avxvnni_kernels(t); break;
#endif
#if GRCONV_INT8_AVX512VNNI
      case Isa::avx512vnni: register_avx512vnni_kernels(t); break;
#endif
#if GRCONV_INT8_NEON
      case Isa::neon: register_neon_kernels(t); break;
#endif
#if GRCONV_INT8_NEON_DOTPROD
      case Isa::neon_dotprod: register_neon_dotprod_kernels(t); break;
#endif
#if GRCONV_INT8_NEON_I8MM
      case Isa::neon_i8mm: register_neon_i8mm_kernels(t); break;
#endif
      default: break;
    }
    tables[size_t(isa)] = t;
    available[size_t(isa)] = true;
  }
};

const Registry& registry() {
  static const Registry r;  // thread-safe once-guard
  return r;
}

}  // namespace

bool int8_isa_registered(Isa isa) {
  switch (isa) {
    case Isa::scalar: return true;
#if GRCONV_INT8_AVX2
    case Isa::avx2: return true;
#endif
#if GRCONV_INT8_AVXVNNI
    case Isa::avxvnni: return true;
#endif
#if GRCONV_INT8_AVX512VNNI
    case Isa::avx512vnni: return true;
#endif
#if GRCONV_INT8_NEON
    case Isa::neon: return true;
#endif
#if GRCONV_INT8_NEON_DOTPROD
    case Isa::neon_dotprod: return true;
#endif
#if GRCONV_INT8_NEON_I8MM
    case Isa::neon_i8mm: return true;
#endif
    default: return false;
  }
}

const Int8Kernels& int8_kernels(Isa isa) {
  const size_t i = size_t(isa);
  if (i >= kIsaCount) throw std::invalid_argument("int8 kernels: unknown ISA");
  const Registry& r = registry();
  if (!r.available[i]) {
    if (!isa_built(isa)) throw std::invalid_argument(std::string("ISA ") + isa_name(isa) + " was not built");
    throw std::invalid_argument(std::string("ISA ") + isa_name(isa) + " is not supported by this CPU");
  }
  return r.tables[i];
}

const Int8Kernels& int8_kernels(std::string_view request) { return int8_kernels(resolve_isa(request)); }

}  // namespace grconv::kernels::int8
