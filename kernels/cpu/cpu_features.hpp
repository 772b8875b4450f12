#pragma once
// What the CPU can run and what this build contains. The CPU is probed once (cpuid/xgetbv on x86-64,
// getauxval on aarch64); the kernels pick their ISA from here, never inside a hot loop.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace grconv::kernels {

// Kernel families, slowest first. Each non-scalar one is a set of translation units with their own flags.
// aarch64: neon (plain Advanced SIMD, every ARMv8-A core), neon_dotprod (sdot, ARMv8.2-A+dotprod: Cortex-A55/A76
// and later), neon_i8mm (usmmla + usdot, ARMv8.6-A I8MM: Cortex-A510/A710/X2, Neoverse V1/N2 and later).
enum class Isa { scalar, avx2, avxvnni, avx512vnni, neon_dotprod, neon, neon_i8mm };

// Slowest first within each architecture (best_available_isa() takes the last available one).
inline constexpr Isa kAllIsas[] = {Isa::scalar, Isa::avx2,         Isa::avxvnni,  Isa::avx512vnni,
                                   Isa::neon,   Isa::neon_dotprod, Isa::neon_i8mm};

const char* isa_name(Isa isa);  // "scalar", "avx2", "avxvnni", "avx512vnni", "neon", "neon_dotprod", "neon_i8mm"
std::optional<Isa> parse_isa(std::string_view name);  // the names above; "auto" is not an ISA

struct CpuFeatures {
  // x86-64 (each flag already includes the OS support for the register state it needs, via xgetbv)
  bool sse41 = false, avx = false, avx2 = false, fma = false;
  bool avx512f = false, avx512bw = false, avx512vl = false, avx512dq = false, avx512vnni = false;
  bool avxvnni = false;  // VEX-encoded vpdpbusd on ymm (Alder Lake, Zen 5)
  // aarch64
  bool neon = false, dotprod = false, i8mm = false;  // HWCAP_ASIMD, HWCAP_ASIMDDP, HWCAP2_I8MM
  std::string vendor, brand;                         // "AuthenticAMD", "AMD EPYC ..." (x86 only; empty elsewhere)
};

const CpuFeatures& cpu_features();    // probed once, thread-safe
std::string describe_cpu_features();  // "avx2 fma avx512f ... (AMD EPYC ...)" for logs and --help

bool isa_built(Isa isa);             // compiled into this binary
bool isa_supported_by_cpu(Isa isa);  // the CPU (and OS) can execute it
std::vector<Isa> built_isas();
std::vector<Isa> available_isas();  // built and supported, slowest first; always starts with scalar
Isa best_available_isa();

// The ISA to use for a request: "auto" or "" → $GRCONV_ISA when set (for A/B runs), else the best available;
// a named ISA → that one. Throws std::invalid_argument naming the problem when the name is unknown, the ISA
// was not built, or this CPU cannot run it.
inline constexpr const char* kIsaEnvVar = "GRCONV_ISA";
Isa resolve_isa(std::string_view request);

}  // namespace grconv::kernels
