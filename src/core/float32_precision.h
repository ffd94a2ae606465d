// float64 samples in float32, in which waveiso computes every frame. Volume::from_samples refuses
// the samples float32 cannot hold at all (beyond its range, or varying samples that all round to
// one value). For samples it holds only coarsely, the Python Volume keeps a note
// (float32_precision_note), with which Renderer warns. Both give the same advice (float32_hint).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace waveiso {

// How to bring samples of magnitude up to `big`, spread over `spread` from `lo`, to where float32
// holds them: an offset where they lie far from 0 for their spread, else a power of ten.
inline std::string float32_hint(double big, double spread, double lo) {
  char text[120];
  if (big > 2.0 * spread)
    std::snprintf(text, sizeof text, "subtract an offset such as %.7g from the samples and the isovalue", lo);
  else
    std::snprintf(text, sizeof text, "rescale the samples and the isovalue (e.g. multiply them by 1e%d)",
                  -int(std::floor(std::log10(big))));
  return text;
}

// float32 must resolve at least 2^16 steps across the value range: the resolution of a uint16
// volume, which float32 holds exactly. Coarser than that, the cast quantises the field (a volume
// of 1e5 + x/1000 keeps 33 steps of 1/128) and moves the surface by up to half a step over the
// local gradient, far beyond the root finder's tolerance.
inline constexpr double kMinFloat32Steps = 65536.0;

// The warning for float64 samples whose float32 values span [lo, hi] in fewer than
// kMinFloat32Steps steps of float32 (the range after the conversion, which the Volume keeps);
// empty where float32 resolves them finely enough.
inline std::string float32_precision_note(float lo, float hi) {
  const float big = std::fmax(std::fabs(lo), std::fabs(hi));
  const double step = double(std::nextafter(big, INFINITY)) - double(big);
  const double steps = (double(hi) - double(lo)) / step;
  if (!(hi > lo) || steps >= kMinFloat32Steps) return {};
  char text[240];
  std::snprintf(text, sizeof text,
                "float64 samples in [%.9g, %.9g] lose precision in float32, in which waveiso computes: steps of "
                "%.3g, only %.0f across the value range (a uint16 volume has 65536), so the surface is quantised; ",
                double(lo), double(hi), step, steps);
  return text + float32_hint(big, double(hi) - double(lo), lo);
}

} // namespace waveiso
