#pragma once
#include <filesystem>

namespace unidiff {

/// The folder holding `baxter/` and the exported weights. The environment
/// variable UNIDIFF_MODELS_DIR overrides the source tree's `models/`.
std::filesystem::path modelsDir();

}  // namespace unidiff
