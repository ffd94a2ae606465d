// Where a GPU benchmark's CUDA results differ from the CPU's. They are recorded, printed and
// saved with the figures rather than ending the run: on a first GPU run, one grazing ray that
// rounds differently must not throw away every measurement. The benchmark then exits 1, so
// that scripts/gpu-check reports the step as failed, with what differed.
#pragma once

#include <iostream>
#include <string>
#include <vector>

#include "../../src/cuda/frame_agreement.h"
#include "../report.h"

namespace waveiso::bench {

class Disagreements {
 public:
  explicit Disagreements(std::string bench) : bench_(std::move(bench)) {}

  // Records `what` differs: `problem` (empty: nothing differs). True where it agreed.
  bool check(const std::string& problem, const std::string& what) {
    if (problem.empty()) return true;
    const std::string line = what + ": " + problem;
    std::cerr << bench_ << ": CUDA result differs from the CPU's (" << line << ")\n";
    std::cout << "\n**CUDA result differs from the CPU's** (" << line << ")\n" << std::flush;
    list_.push_back(line);
    return false;
  }

  bool check(const Frame& cpu, const Frame& gpu, const FrameAgreementLimits& limits, const std::string& what) {
    return check(compare_frames(cpu, gpu, limits).problem(limits), what);
  }

  Json json() const {
    Json a = Json::array();
    for (const std::string& line : list_) a.push(line);
    return a;
  }
  int exit_status() const { return list_.empty() ? 0 : 1; }

 private:
  std::string bench_;
  std::vector<std::string> list_;
};

} // namespace waveiso::bench
