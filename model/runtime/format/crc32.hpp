#pragma once
// CRC-32 (IEEE 802.3, the zlib/PNG polynomial) for the model file's integrity check.
#include <cstddef>
#include <cstdint>

namespace grconv {

uint32_t crc32(const void* data, size_t size, uint32_t crc = 0);

}  // namespace grconv
