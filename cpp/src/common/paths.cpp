#include "unidiff/common/paths.hpp"

#include <cstdlib>

namespace unidiff {

std::filesystem::path modelsDir() {
  if (const char* env = std::getenv("UNIDIFF_MODELS_DIR"); env != nullptr && *env != '\0') {
    return std::filesystem::path(env);
  }
  return std::filesystem::path(UNIDIFF_MODELS_DIR);
}

}  // namespace unidiff
