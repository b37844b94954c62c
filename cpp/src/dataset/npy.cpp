#include "unidiff/dataset/npy.hpp"

#include <cstring>
#include <fstream>
#include <numeric>
#include <sstream>

#include "unidiff/common/error.hpp"
#include "unidiff/io/atomic_write.hpp"

namespace unidiff {

namespace {

struct NpyHeader {
  char kind = 0;  ///< 'i', 'u' or 'f'
  int bytes = 0;
  std::vector<std::size_t> shape;
};

NpyHeader readHeader(std::ifstream& in, const std::string& name) {
  char magic[8];
  if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0) throw InputError(name, "not a .npy file");
  std::uint32_t header_len = 0;
  unsigned char b[4] = {0, 0, 0, 0};
  in.read(reinterpret_cast<char*>(b), magic[6] == 1 ? 2 : 4);
  header_len = static_cast<std::uint32_t>(b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<std::uint32_t>(b[3]) << 24));
  std::string header(header_len, '\0');
  if (!in.read(header.data(), header_len)) throw InputError(name, "truncated .npy header");
  // The header is a Python dict literal: {'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }
  auto value_after = [&](const std::string& key) -> std::size_t {
    const std::size_t k = header.find("'" + key + "'");
    if (k == std::string::npos) throw InputError(name, "no '" + key + "' in the .npy header");
    return header.find(':', k) + 1;
  };
  const std::size_t d = header.find('\'', value_after("descr"));
  const std::size_t d_end = header.find('\'', d + 1);
  const std::string descr = d == std::string::npos || d_end == std::string::npos ? "" : header.substr(d + 1, d_end - d - 1);
  NpyHeader h;
  if (descr.size() != 3 || (descr[0] != '<' && descr[0] != '|') || std::string("iuf").find(descr[1]) == std::string::npos ||
      std::string("1248").find(descr[2]) == std::string::npos) {
    throw InputError(name, "expected a little-endian numeric array, header " + header);
  }
  h.kind = descr[1];
  h.bytes = descr[2] - '0';
  if (header.compare(header.find_first_not_of(' ', value_after("fortran_order")), 4, "True") == 0) {
    throw InputError(name, "Fortran order not supported");
  }
  const std::size_t open = header.find('(', value_after("shape"));
  const std::size_t close = header.find(')', open);
  if (open == std::string::npos || close == std::string::npos) throw InputError(name, "no shape in the .npy header");
  std::stringstream dims(header.substr(open + 1, close - open - 1));
  std::string dim;
  while (std::getline(dims, dim, ',')) {
    if (dim.find_first_not_of(' ') == std::string::npos) continue;
    try {
      h.shape.push_back(std::stoull(dim));
    } catch (const std::exception&) {
      throw InputError(name, "bad shape in the .npy header: " + header);
    }
  }
  return h;
}

std::size_t count(const std::vector<std::size_t>& shape) {
  return std::accumulate(shape.begin(), shape.end(), std::size_t{1}, std::multiplies<>());
}

std::vector<unsigned char> readBody(std::ifstream& in, const NpyHeader& h, const std::string& name) {
  std::vector<unsigned char> raw(count(h.shape) * static_cast<std::size_t>(h.bytes));
  if (!in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size()))) {
    throw InputError(name, "truncated .npy data");
  }
  return raw;
}

}  // namespace

std::vector<std::int64_t> readNpyIntegers(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(name, "file not found");
  const NpyHeader h = readHeader(in, name);
  if (h.kind == 'f') throw InputError(name, "expected an integer array");
  if (h.shape.size() != 1) throw InputError(name, "expected a 1-D array");
  const std::vector<unsigned char> raw = readBody(in, h, name);
  const std::size_t n = h.shape[0];
  const auto bytes = static_cast<std::size_t>(h.bytes);
  std::vector<std::int64_t> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t v = 0;
    for (std::size_t k = 0; k < bytes; ++k) v |= static_cast<std::uint64_t>(raw[i * bytes + k]) << (8 * k);
    if (h.kind == 'i' && bytes < 8 && ((v >> (8 * bytes - 1)) & 1u)) v |= ~0ull << (8 * bytes);  // sign-extend
    out[i] = static_cast<std::int64_t>(v);
  }
  return out;
}

std::vector<double> readNpyFloats(const std::filesystem::path& file, std::vector<std::size_t>& shape) {
  const std::string name = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(name, "file not found");
  const NpyHeader h = readHeader(in, name);
  if (h.kind != 'f' || (h.bytes != 4 && h.bytes != 8)) throw InputError(name, "expected a float32 or float64 array");
  const std::vector<unsigned char> raw = readBody(in, h, name);
  shape = h.shape;
  std::vector<double> out(count(h.shape));
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (h.bytes == 4) {
      float f;
      std::memcpy(&f, raw.data() + 4 * i, 4);
      out[i] = f;
    } else {
      std::memcpy(&out[i], raw.data() + 8 * i, 8);
    }
  }
  return out;
}

void writeNpyFloat32(const std::filesystem::path& file, const std::vector<float>& data, const std::vector<std::size_t>& shape) {
  if (count(shape) != data.size()) throw std::invalid_argument("writeNpyFloat32: shape does not match the data");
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
