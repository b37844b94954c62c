#pragma once
// NumPy .npy files (format 1.0/2.0, C order, little endian): how the Python
// layer and the C++ tools exchange arrays.
#include <cstdint>
#include <filesystem>
#include <vector>

namespace unidiff {

/// A 1-D integer array (any of i1 i2 i4 i8 u1 u2 u4). Throws InputError naming the file.
std::vector<std::int64_t> readNpyIntegers(const std::filesystem::path& file);

/// A float array (f4 or f8) of any shape, as doubles in C order; `shape` receives its shape.
std::vector<double> readNpyFloats(const std::filesystem::path& file, std::vector<std::size_t>& shape);

/// Writes a float32 array of `shape` (C order) atomically.
void writeNpyFloat32(const std::filesystem::path& file, const std::vector<float>& data, const std::vector<std::size_t>& shape);

}  // namespace unidiff
