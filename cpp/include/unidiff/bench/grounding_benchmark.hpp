#pragma once
// The grounding benchmark (`unidiff_bench grounding`): time per stage of
// reading a scene and grounding it, over repeated runs.
#include <filesystem>
#include <ostream>

namespace unidiff {

/// Loads `task_file` (its scene, masks and camera), then `runs` times: reads
/// the PLY and masks and runs the grounding stage, once with the task's object
/// mask and once recovering the object without it. Prints the median and p95
/// of each stage (ms) to `out`. Returns 0; throws InputError on bad input.
int runGroundingBenchmark(const std::filesystem::path& task_file, int runs, std::ostream& out);

}  // namespace unidiff
