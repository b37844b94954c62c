#pragma once
// Helpers shared by the C++ tests: temporary folders and running a program.
#include <filesystem>
#include <string>
#include <vector>

namespace unidiff::test {

/// A fresh, empty folder under the system temp dir, removed when the object dies.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

struct RunResult {
  int exit_code = -1;   ///< the program's exit status; 128+signal when it died of a signal
  std::string out;      ///< stdout
  std::string err;      ///< stderr
};

/// Runs `program` with `args` (no shell), capturing stdout and stderr.
RunResult runProgram(const std::string& program, const std::vector<std::string>& args);

/// The folder of files committed for the tests (tests/data).
std::filesystem::path dataDir();
/// The repository root.
std::filesystem::path sourceDir();

}  // namespace unidiff::test
