#pragma once
// SHA-256 (FIPS 180-4) for import provenance: the model file records the checkpoint's digest so it can be
// matched against published checksums (e.g. ../shared/models/*/SHA256SUMS).
#include <array>
#include <cstdint>
#include <span>
#include <string>

namespace grconv {

std::array<uint8_t, 32> sha256(std::span<const uint8_t> data);
std::string sha256_hex(std::span<const uint8_t> data);

}  // namespace grconv
