#pragma once
// `unidiff_bench table1|table2`: the paper's Table 1 (single arm) and Table 2
// (dual arm) analogues. Their procedural scenes come from the Python world,
// so the command hands over to the project's Python benchmark
// (python/unidiffgrasp/bench/single_arm.py, dual_arm.py) with the same
// arguments, pointing it at this build's unidiff_grasp and unidiff_sim.
#include <string>
#include <vector>

namespace unidiff {

/// Replaces this process with `<source>/.venv/bin/python -m
/// unidiffgrasp.bench.{single_arm|dual_arm} args...` (UNIDIFF_PYTHON
/// overrides the interpreter). UNIDIFF_GRASP_EXE and UNIDIFF_SIM_EXE default
/// to the binaries beside `self_exe`. Returns only on failure: throws
/// InputError naming the interpreter when it is missing.
int runTableBenchmark(int table, const std::vector<std::string>& args, const std::string& self_exe);

}  // namespace unidiff
