#pragma once
// The `unidiff_grasp` program: flags -> inputs -> pipeline -> result.json.
namespace unidiff {

/// Runs the program; returns the process exit code (0 ok, 2 bad input, 1 internal error).
int runGraspCli(int argc, char** argv);

}  // namespace unidiff
