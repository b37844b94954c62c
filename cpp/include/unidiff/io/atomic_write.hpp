#pragma once
// Output files are written whole or not at all: into a temporary file in the
// same folder, then renamed over the target.
#include <filesystem>
#include <functional>
#include <string>

namespace unidiff {

/// Throws InputError naming `file` when its folder does not exist, so that a
/// program can refuse an output path before doing any work.
void requireOutputFolder(const std::filesystem::path& file);

/// Calls `write(tmp)` with a temporary path in `file`'s folder that keeps
/// `file`'s extension (so encoders that go by it still work); renames it over
/// `file` when `write` returns true, removes it otherwise. Throws InputError
/// naming `file` on any failure; nothing is left behind.
void writeAtomically(const std::filesystem::path& file, const std::function<bool(const std::filesystem::path&)>& write);

}  // namespace unidiff
