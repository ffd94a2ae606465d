// Command line shared by the benchmarks:
//   --quick       a few seconds instead of up to a minute (CI smoke runs; numbers are noisy)
//   --data DIR    where the volumes live (default: $WAVEISO_SHARED_DATA if set, as for the tests,
//                 else the shared data directory beside the repository)
//   --json PATH   where to write the JSON record (default: bench/results/<name>.json)
#pragma once

#include <cstdlib>
#include <iostream>
#include <string>

#ifndef WAVEISO_BENCH_DATA_DIR
#define WAVEISO_BENCH_DATA_DIR "../shared/data"
#endif
#ifndef WAVEISO_BENCH_RESULTS_DIR
#define WAVEISO_BENCH_RESULTS_DIR "bench/results"
#endif

namespace waveiso::bench {

struct BenchOptions {
  bool quick = false;
  std::string data_dir = WAVEISO_BENCH_DATA_DIR;
  std::string json_path;
};

// Exits with a usage message on an unknown argument.
inline BenchOptions parse_options(int argc, char** argv, const std::string& name) {
  BenchOptions opt;
  if (const char* env = std::getenv("WAVEISO_SHARED_DATA"); env && *env) opt.data_dir = env;
  opt.json_path = std::string(WAVEISO_BENCH_RESULTS_DIR) + "/" + name + ".json";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--quick") {
      opt.quick = true;
    } else if (a == "--data" && i + 1 < argc) {
      opt.data_dir = argv[++i];
    } else if (a == "--json" && i + 1 < argc) {
      opt.json_path = argv[++i];
    } else {
      std::cerr << "usage: " << argv[0] << " [--quick] [--data DIR] [--json PATH]\n";
      std::exit(2);
    }
  }
  return opt;
}

} // namespace waveiso::bench
