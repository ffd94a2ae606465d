// The Table 3 datasets as the GPU benchmarks read them: gzip-compressed volumes through
// `gzip -dc`, so that a bare GPU machine needs no zlib.
#pragma once

#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "../../src/core/volume.h"
#include "../table3.h"

namespace waveiso::bench {

// The file's bytes (decompressed through gzip for .gz), or nothing if missing or short.
inline std::vector<unsigned char> read_volume_bytes(const std::string& path, std::size_t expected) {
  std::vector<unsigned char> out(expected);
  std::size_t got = 0;
  if (path.size() > 3 && path.compare(path.size() - 3, 3, ".gz") == 0) {
    if (!std::ifstream(path)) return {};
    FILE* pipe = popen(("gzip -dc '" + path + "'").c_str(), "r");
    if (!pipe) return {};
    got = std::fread(out.data(), 1, expected, pipe);
    pclose(pipe);
  } else {
    std::ifstream in(path, std::ios::binary);
    in.read(reinterpret_cast<char*>(out.data()), std::streamsize(expected));
    got = std::size_t(in.gcount());
  }
  if (got != expected) return {};
  return out;
}

inline std::optional<waveiso::Volume> load(const Dataset& ds, const std::string& dir) {
  const std::size_t count = std::size_t(ds.n[0]) * ds.n[1] * ds.n[2];
  const std::vector<unsigned char> bytes = read_volume_bytes(dir + "/" + ds.file, count * (ds.uint16 ? 2 : 1));
  if (bytes.empty()) return std::nullopt;
  if (ds.uint16) {
    std::vector<std::uint16_t> s(count);
    std::memcpy(s.data(), bytes.data(), 2 * count);
    return waveiso::Volume::from_samples(s.data(), ds.n[0], ds.n[1], ds.n[2], ds.spacing, {0, 0, 0});
  }
  return waveiso::Volume::from_samples(bytes.data(), ds.n[0], ds.n[1], ds.n[2], ds.spacing, {0, 0, 0});
}

} // namespace waveiso::bench
