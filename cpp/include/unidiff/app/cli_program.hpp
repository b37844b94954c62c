#pragma once
// What every program of the project does around its work: parse the flags,
// run, and turn a failure into one line on stderr and an exit code.
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace unidiff {

/// Exit codes: 0 success, 2 bad input (a flag, a file), 1 internal error.
/// `body` runs after a successful parse; an InputError it throws becomes
/// "<program>: error: <input>: <what>", anything else "<program>: internal error: ...".
int runCliProgram(const std::string& program, CLI::App& app, int argc, char** argv, const std::function<int()>& body);

}  // namespace unidiff
