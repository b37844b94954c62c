#include "unidiff/dataset/npy.hpp"

#include <cstring>
#include <fstream>
#include <numeric>
#include <regex>
#include <sstream>

#include "unidiff/common/error.hpp"
#include "unidiff/io/atomic_write.hpp"

namespace unidiff {

std::vector<std::int64_t> readNpyIntegers(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(name, "file not found");
  char magic[8];
  if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0) throw InputError(name, "not a .npy file");
  std::uint32_t header_len = 0;
  if (magic[6] == 1) {
    unsigned char b[2];
    in.read(reinterpret_cast<char*>(b), 2);
    header_len = static_cast<std::uint32_t>(b[0] | (b[1] << 8));
  } else {
    unsigned char b[4];
    in.read(reinterpret_cast<char*>(b), 4);
    header_len = static_cast<std::uint32_t>(b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<std::uint32_t>(b[3]) << 24));
  }
  std::string header(header_len, '\0');
  if (!in.read(header.data(), header_len)) throw InputError(name, "truncated .npy header");
  std::smatch m;
  if (!std::regex_search(header, m, std::regex("'descr':\\s*'([<|])([iu])([1248])'"))) {
    throw InputError(name, "expected a little-endian integer array, header " + header);
  }
  const bool is_signed = m[2] == "i";
  const int bytes = std::stoi(m[3]);
  if (std::regex_search(header, std::regex("'fortran_order':\\s*True"))) throw InputError(name, "Fortran order not supported");
  std::smatch s;
  if (!std::regex_search(header, s, std::regex("'shape':\\s*\\((\\d+),?\\s*\\)"))) throw InputError(name, "expected a 1-D array");
  const std::size_t n = std::stoull(s[1]);
  std::vector<unsigned char> raw(n * static_cast<std::size_t>(bytes));
  if (!in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size()))) {
    throw InputError(name, "truncated .npy data: header declares " + std::to_string(n) + " values");
  }
  std::vector<std::int64_t> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t v = 0;
    for (int b = 0; b < bytes; ++b) v |= static_cast<std::uint64_t>(raw[i * static_cast<std::size_t>(bytes) + static_cast<std::size_t>(b)]) << (8 * b);
    if (is_signed && bytes < 8 && (v >> (8 * bytes - 1)) & 1u) v |= ~0ull << (8 * bytes);  // sign-extend
    out[i] = static_cast<std::int64_t>(v);
  }
  return out;
}

void writeNpyFloat32(const std::filesystem::path& file, const std::vector<float>& data, const std::vector<std::size_t>& shape) {
  const std::size_t count = std::accumulate(shape.begin(), shape.end(), std::size_t{1}, std::multiplies<>());
  if (count != data.size()) throw std::invalid_argument("writeNpyFloat32: shape does not match the data");
  std::ostringstream dims;
  for (std::size_t i = 0; i < shape.size(); ++i) dims << shape[i] << (shape.size() == 1 || i + 1 < shape.size() ? "," : "");
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + dims.str() + "), }";
  const std::size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header.push_back('\n');
  writeAtomically(file, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write("\x93NUMPY\x01\x00", 8);
    const auto len = static_cast<std::uint16_t>(header.size());
    const char len_bytes[2] = {static_cast<char>(len & 0xff), static_cast<char>(len >> 8)};
    out.write(len_bytes, 2);
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size() * sizeof(float)));
    return static_cast<bool>(out);
  });
}

}  // namespace unidiff
