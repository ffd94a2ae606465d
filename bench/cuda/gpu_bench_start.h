// The GPU benchmarks' common start: the usual options (cli.h) plus --smoke (each configuration
// once, checked against the CPU) and --status (print the device and exit), and a clear exit
// status 2 where the CUDA backend cannot run (scripts/gpu-check tells these apart).
#pragma once

#include <cstring>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "../../src/cuda/cuda_backend.h"
#include "../cli.h"
#include "../report.h"
#include "disagreements.h"

namespace waveiso::bench {

struct GpuBenchStart {
  BenchOptions options;
  bool smoke = false;
  std::optional<int> exit; // set: return it from main, nothing to benchmark
};

inline GpuBenchStart start_gpu_bench(int argc, char** argv, const std::string& name) {
  GpuBenchStart s;
  bool status_only = false;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--smoke") == 0) s.smoke = true;
    else if (std::strcmp(argv[i], "--status") == 0) status_only = true;
    else rest.push_back(argv[i]);
  }
  s.options = parse_options(int(rest.size()), rest.data(), name);
  const CudaStatus& status = cuda_status();
  if (!status.available) {
    std::cerr << name << "_bench: CUDA backend not available: " << status.reason << '\n';
    s.exit = 2;
  } else if (status_only) {
    std::cout << status.device << '\n';
    s.exit = 0;
  }
  return s;
}

// The fields a GPU benchmark's JSON opens with: the device, the compiler, the host, the render
// kernel's thread block, whether the run got to its end, and what disagreed with the CPU.
inline Json gpu_run_json(int block_x, int block_y, bool complete, const Disagreements& disagreements) {
  return Json::object()
      .set("device", cuda_status().device)
      .set("nvcc", WAVEISO_BENCH_CUDA_COMPILER)
      .set("architectures", WAVEISO_BENCH_CUDA_ARCHITECTURES)
      .set("host", machine_json())
      .set("block", Json::object().set("x", block_x).set("y", block_y))
      .set("complete", complete)
      .set("disagreements", disagreements.json());
}

// main() of a GPU benchmark: run(argc, argv), with an exception (a CUDA error, say) reported
// as one line and exit status 1 after what was printed so far is flushed.
inline int guarded_main(const char* name, int (*run)(int, char**), int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cout << std::flush;
    std::cerr << name << ": " << e.what() << '\n';
    return 1;
  }
}

} // namespace waveiso::bench
