#pragma once
// Per-ISA peak loops (internal to kernels/cpu). Each returns the operations it performed.
#include <cstdint>

namespace grconv::kernels::detail {

uint64_t peak_vnni_zmm(uint64_t blocks);     // peak_avx512vnni.cpp
uint64_t peak_fma_zmm(uint64_t blocks);      // peak_avx512vnni.cpp
uint64_t peak_vnni_ymm(uint64_t blocks);     // peak_avxvnni.cpp
uint64_t peak_maddubs_ymm(uint64_t blocks);  // peak_avx2.cpp
uint64_t peak_fma_ymm(uint64_t blocks);      // peak_avx2.cpp

}  // namespace grconv::kernels::detail
