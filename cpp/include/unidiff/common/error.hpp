#pragma once
// The caller's mistakes: a bad file, a wrong size, a missing field. Each error
// names the input it is about, so that the programs can print one line
// "<input>: <what is wrong>" and exit non-zero.
#include <stdexcept>
#include <string>

namespace unidiff {

class InputError : public std::runtime_error {
 public:
  InputError(std::string input, const std::string& what)
      : std::runtime_error(input + ": " + what), input_(std::move(input)) {}
  /// The file, flag or field the error is about.
  const std::string& input() const { return input_; }

 private:
  std::string input_;
};

}  // namespace unidiff
