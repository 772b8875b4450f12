#include "kernels/cpu/cpu_features.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#define GRCONV_CPU_X86 1
#elif defined(__aarch64__)
#include <sys/auxv.h>
#define GRCONV_CPU_AARCH64 1
#endif

namespace grconv::kernels {
namespace {

#if GRCONV_CPU_X86
struct CpuidRegs {
  uint32_t eax = 0, ebx = 0, ecx = 0, edx = 0;
};

CpuidRegs cpuid(uint32_t leaf, uint32_t subleaf) {
  CpuidRegs r;
  if (!__get_cpuid_count(leaf, subleaf, &r.eax, &r.ebx, &r.ecx, &r.edx)) return {};
  return r;
}

// xgetbv(0) without needing -mxsave for the intrinsic. Only called when OSXSAVE is set.
uint64_t xgetbv0() {
  uint32_t lo = 0, hi = 0;
  __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  return (uint64_t{hi} << 32) | lo;
}

bool bit(uint32_t reg, int n) { return (reg >> n) & 1u; }

CpuFeatures probe() {
  CpuFeatures f;
  const CpuidRegs leaf0 = cpuid(0, 0);
  const uint32_t max_leaf = leaf0.eax;
  char vendor[13] = {};
  std::memcpy(vendor + 0, &leaf0.ebx, 4);
  std::memcpy(vendor + 4, &leaf0.edx, 4);
  std::memcpy(vendor + 8, &leaf0.ecx, 4);
  f.vendor = vendor;

  const CpuidRegs leaf1 = max_leaf >= 1 ? cpuid(1, 0) : CpuidRegs{};
  f.sse41 = bit(leaf1.ecx, 19);
  const bool osxsave = bit(leaf1.ecx, 27);
  const uint64_t xcr0 = osxsave ? xgetbv0() : 0;
  const bool os_ymm = (xcr0 & 0x6) == 0x6;    // XMM and YMM state enabled by the OS
  const bool os_zmm = (xcr0 & 0xE6) == 0xE6;  // plus opmask, ZMM0-15 upper halves, ZMM16-31
  f.avx = os_ymm && bit(leaf1.ecx, 28);
  f.fma = f.avx && bit(leaf1.ecx, 12);

  const CpuidRegs leaf7 = max_leaf >= 7 ? cpuid(7, 0) : CpuidRegs{};
  const CpuidRegs leaf7_1 = (max_leaf >= 7 && leaf7.eax >= 1) ? cpuid(7, 1) : CpuidRegs{};
  f.avx2 = f.avx && bit(leaf7.ebx, 5);
  f.avx512f = os_zmm && bit(leaf7.ebx, 16);
  f.avx512dq = f.avx512f && bit(leaf7.ebx, 17);
  f.avx512bw = f.avx512f && bit(leaf7.ebx, 30);
  f.avx512vl = f.avx512f && bit(leaf7.ebx, 31);
  f.avx512vnni = f.avx512f && bit(leaf7.ecx, 11);
  f.avxvnni = f.avx2 && bit(leaf7_1.eax, 4);

  const uint32_t max_ext = cpuid(0x80000000u, 0).eax;
  if (max_ext >= 0x80000004u) {
    char brand[49] = {};
    for (uint32_t i = 0; i < 3; ++i) {
      const CpuidRegs r = cpuid(0x80000002u + i, 0);
      std::memcpy(brand + 16 * i + 0, &r.eax, 4);
      std::memcpy(brand + 16 * i + 4, &r.ebx, 4);
      std::memcpy(brand + 16 * i + 8, &r.ecx, 4);
      std::memcpy(brand + 16 * i + 12, &r.edx, 4);
    }
    std::string b = brand;
    while (!b.empty() && b.back() == ' ') b.pop_back();
    while (!b.empty() && b.front() == ' ') b.erase(b.begin());
    f.brand = b;
  }
  return f;
}
#elif GRCONV_CPU_AARCH64
// Bits of the Linux auxiliary vector (asm/hwcap.h), spelled out so older libc headers do not matter.
constexpr unsigned long kHwcapAsimd = 1ul << 1;     // AT_HWCAP: Advanced SIMD
constexpr unsigned long kHwcapAsimdDp = 1ul << 20;  // AT_HWCAP: sdot/udot (FEAT_DotProd)
constexpr unsigned long kHwcap2I8mm = 1ul << 13;    // AT_HWCAP2: smmla/usdot (FEAT_I8MM)

CpuFeatures probe() {
  CpuFeatures f;
  const unsigned long hwcap = getauxval(AT_HWCAP);
  const unsigned long hwcap2 = getauxval(AT_HWCAP2);
  f.neon = (hwcap & kHwcapAsimd) != 0;
  f.dotprod = f.neon && (hwcap & kHwcapAsimdDp) != 0;
  f.i8mm = f.neon && (hwcap2 & kHwcap2I8mm) != 0;
  return f;
}
#else
CpuFeatures probe() { return {}; }
#endif

}  // namespace

const char* isa_name(Isa isa) {
  switch (isa) {
    case Isa::scalar: return "scalar";
    case Isa::avx2: return "avx2";
    case Isa::avxvnni: return "avxvnni";
    case Isa::avx512vnni: return "avx512vnni";
    case Isa::neon: return "neon";
    case Isa::neon_dotprod: return "neon_dotprod";
    case Isa::neon_i8mm: return "neon_i8mm";
  }
  return "unknown";
}

std::optional<Isa> parse_isa(std::string_view name) {
  for (Isa isa : kAllIsas)
    if (name == isa_name(isa)) return isa;
  return std::nullopt;
}

const CpuFeatures& cpu_features() {
  static const CpuFeatures features = probe();  // C++ guarantees a thread-safe one-time init
  return features;
}

std::string describe_cpu_features() {
  const CpuFeatures& f = cpu_features();
  std::string s;
  auto add = [&s](bool on, const char* name) {
    if (!on) return;
    if (!s.empty()) s += ' ';
    s += name;
  };
  add(f.sse41, "sse4.1");
  add(f.avx, "avx");
  add(f.avx2, "avx2");
  add(f.fma, "fma");
  add(f.avx512f, "avx512f");
  add(f.avx512dq, "avx512dq");
  add(f.avx512bw, "avx512bw");
  add(f.avx512vl, "avx512vl");
  add(f.avx512vnni, "avx512vnni");
  add(f.avxvnni, "avxvnni");
  add(f.neon, "neon");
  add(f.dotprod, "dotprod");
  add(f.i8mm, "i8mm");
  if (s.empty()) s = "(no SIMD features detected)";
  if (!f.brand.empty()) s += " (" + f.brand + ")";
  return s;
}

bool isa_built(Isa isa) {
  switch (isa) {
    case Isa::scalar: return true;
#if GRCONV_CPU_X86 && defined(__x86_64__)
#if GRCONV_HAVE_AVX2
    case Isa::avx2: return true;
#endif
#if GRCONV_HAVE_AVXVNNI
    case Isa::avxvnni: return true;
#endif
#if GRCONV_HAVE_AVX512VNNI
    case Isa::avx512vnni: return true;
#endif
#endif
#if GRCONV_CPU_AARCH64 && GRCONV_HAVE_NEON
    case Isa::neon: return true;
    case Isa::neon_dotprod: return true;
    case Isa::neon_i8mm: return true;
#endif
    default: return false;
  }
}

bool isa_supported_by_cpu(Isa isa) {
  const CpuFeatures& f = cpu_features();
  switch (isa) {
    case Isa::scalar: return true;
    case Isa::avx2: return f.avx2 && f.fma;
    case Isa::avxvnni: return f.avx2 && f.fma && f.avxvnni;
    case Isa::avx512vnni: return f.avx2 && f.fma && f.avx512f && f.avx512bw && f.avx512vl && f.avx512dq && f.avx512vnni;
    case Isa::neon: return f.neon;
    case Isa::neon_dotprod: return f.neon && f.dotprod;
    // Its translation units are built for ARMv8.2-A+dotprod+i8mm, so both extensions must be present.
    case Isa::neon_i8mm: return f.neon && f.dotprod && f.i8mm;
  }
  return false;
}

std::vector<Isa> built_isas() {
  std::vector<Isa> out;
  for (Isa isa : kAllIsas)
    if (isa_built(isa)) out.push_back(isa);
  return out;
}

std::vector<Isa> available_isas() {
  std::vector<Isa> out;
  for (Isa isa : kAllIsas)
    if (isa_built(isa) && isa_supported_by_cpu(isa)) out.push_back(isa);
  return out;
}

Isa best_available_isa() { return available_isas().back(); }

Isa resolve_isa(std::string_view request) {
  std::string_view name = request;
  std::string source = "requested ISA";
  if (name.empty() || name == "auto") {
    const char* env = std::getenv(kIsaEnvVar);
    if (env == nullptr || *env == '\0' || std::string_view(env) == "auto") return best_available_isa();
    name = env;
    source = std::string("ISA from $") + kIsaEnvVar;
  }
  const std::optional<Isa> isa = parse_isa(name);
  if (!isa) {
    std::string known = "auto";
    for (Isa i : kAllIsas) known += std::string(", ") + isa_name(i);
    throw std::invalid_argument(source + " '" + std::string(name) + "' is unknown (known: " + known + ")");
  }
  if (!isa_built(*isa))
    throw std::invalid_argument(source + " '" + std::string(name) + "' was not built into this binary");
  if (!isa_supported_by_cpu(*isa))
    throw std::invalid_argument(source + " '" + std::string(name) + "' is not supported by this CPU (" +
                                describe_cpu_features() + ")");
  return *isa;
}

}  // namespace grconv::kernels
