#pragma once
// Wall time per pipeline stage, in the order the stages ran (result.json's timing_ms).
#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace unidiff {

class StageTimer {
 public:
  using Clock = std::chrono::steady_clock;
  StageTimer() : last_(Clock::now()) {}
  /// Ends the current stage under `name` (milliseconds since the previous mark) and starts the next.
  void mark(const std::string& name) {
    const auto now = Clock::now();
    stages_.emplace_back(name, std::chrono::duration<double, std::milli>(now - last_).count());
    last_ = now;
  }
  /// Restarts the clock without recording (time spent outside any stage).
  void skip() { last_ = Clock::now(); }
  /// Appends the stages another timer measured meanwhile (they cover the time
  /// since this timer's last mark) and restarts the clock.
  void add(const StageTimer& other, const std::string& prefix = "") {
    for (const auto& [n, ms] : other.stages_) stages_.emplace_back(prefix + n, ms);
    last_ = Clock::now();
  }
  const std::vector<std::pair<std::string, double>>& stages() const { return stages_; }
  double totalMs() const {
    double t = 0;
    for (const auto& s : stages_) t += s.second;
    return t;
  }

 private:
  Clock::time_point last_;
  std::vector<std::pair<std::string, double>> stages_;
};

}  // namespace unidiff
