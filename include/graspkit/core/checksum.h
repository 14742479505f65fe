#pragma once
/// @file
/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320): the checksum PNG chunks and zip
/// entries (LibTorch checkpoints) carry, checked before a decoder sees the bytes. std only.

#include <cstddef>
#include <cstdint>

namespace graspkit {

/// The CRC-32 of `n` bytes at `data`; `crc` continues an earlier call's result (0 to start).
std::uint32_t Crc32(const void* data, std::size_t n, std::uint32_t crc = 0);

}  // namespace graspkit
