#pragma once
// CRC-32 (IEEE 802.3, as zlib.crc32): the checksum of exported weights.
#include <cstddef>
#include <cstdint>

namespace unidiff {

std::uint32_t crc32(const void* data, std::size_t size);

}  // namespace unidiff
