#pragma once
// The one typed config of the planner: every tunable a user may set, with its
// default, grouped by pipeline stage, and exposed as --<stage>.<name> flags.
#include <CLI/CLI.hpp>

#include "unidiff/grounding/grounding_config.hpp"

namespace unidiff {

struct PlannerConfig {
  GroundingConfig grounding;
};

/// Adds one flag per tunable to `app` (shown with its default by --help).
void addConfigOptions(CLI::App& app, PlannerConfig& cfg);

}  // namespace unidiff
