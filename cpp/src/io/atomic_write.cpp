#include "unidiff/io/atomic_write.hpp"

#include <unistd.h>

#include "unidiff/common/error.hpp"

namespace unidiff {

namespace {
std::filesystem::path folderOf(const std::filesystem::path& file) {
  return file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
}
}  // namespace

void requireOutputFolder(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folderOf(file), ec)) throw InputError(file.string(), "output folder does not exist");
}

void writeAtomically(const std::filesystem::path& file, const std::function<bool(const std::filesystem::path&)>& write) {
  requireOutputFolder(file);
  const std::filesystem::path tmp =
      folderOf(file) / ("." + file.stem().string() + ".tmp" + std::to_string(::getpid()) + file.extension().string());
  std::error_code ec;
  bool ok = false;
  try {
    ok = write(tmp);
  } catch (...) {
    ok = false;
  }
  if (!ok) {
    std::filesystem::remove(tmp, ec);
    throw InputError(file.string(), "cannot write the file");
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw InputError(file.string(), "cannot rename the temporary file into place");
  }
}

}  // namespace unidiff
