#include "unidiff/bench/table_benchmark.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "unidiff/common/error.hpp"
#include "unidiff/common/paths.hpp"

namespace unidiff {

int runTableBenchmark(int table, const std::vector<std::string>& args, const std::string& self_exe) {
  if (table != 1 && table != 2) throw std::invalid_argument("runTableBenchmark: table 1 or 2");
  namespace fs = std::filesystem;
  const char* env = std::getenv("UNIDIFF_PYTHON");
  const fs::path python = env && *env ? fs::path(env) : modelsDir().parent_path() / ".venv" / "bin" / "python";
  if (::access(python.c_str(), X_OK) != 0) {
    throw InputError(python.string(), "no Python environment to run the benchmark in: run scripts/setup.sh");
  }
  std::error_code ec;
  const fs::path here = fs::canonical(self_exe, ec).parent_path();
  for (const auto& [var, exe] : {std::pair{"UNIDIFF_GRASP_EXE", "unidiff_grasp"}, std::pair{"UNIDIFF_SIM_EXE", "unidiff_sim"}}) {
    if (!ec && fs::exists(here / exe)) ::setenv(var, (here / exe).c_str(), 0);  // the caller's choice wins
  }
  std::vector<std::string> argv_s = {python.string(), "-m",
                                     table == 1 ? "unidiffgrasp.bench.single_arm" : "unidiffgrasp.bench.dual_arm"};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(python.c_str(), argv.data());
  throw InputError(python.string(), std::string("cannot run: ") + std::strerror(errno));
}

}  // namespace unidiff
