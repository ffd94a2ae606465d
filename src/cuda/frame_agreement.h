// How closely two frames of the same scene agree: a CUDA frame against the CPU frame (the same
// source, compiled twice: they differ in rounding only, e.g. nvcc's FMA contraction and powf).
// tests/cuda and the GPU benchmark (which checks every frame it times) share it. Host code only.
//
// Rounding moves a hit by far less than the depth tolerance, except where the ray is tangent to
// the surface: at silhouettes a hit may become a miss, and along a fold a near-tangent hit may
// be kept by one backend and passed by the other (whose hit is then a farther surface). Both
// are allowed for a small fraction of the pixels; a hit-or-miss difference away from the
// reference's silhouette is not allowed unless a caller's limits say so.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "../cpu/render.h"

namespace waveiso {

struct FrameAgreementLimits {
  double depth_tol = 1e-3;       // world units; a common hit further apart is a depth outlier
  double normal_tol_deg = 1.0;   // a common hit within depth_tol whose normals differ more: an outlier
  int rgba_tol = 2;              // ... whose colour channels differ more: an outlier
  double fraction = 1e-3;        // outliers of each kind: at most this fraction of the hits ...
  std::int64_t floor = 4;        // ... or this many, whichever is larger
  // Hit-or-miss differences where the reference's 3×3 neighbourhood agrees: none by default (a
  // finder that misses a simple root under other rounding is a disagreement, not a tangent ray).
  std::int64_t off_silhouette = 0;
};

struct FrameAgreement {
  std::int64_t pixels = 0, hits_ref = 0, hits_test = 0;
  std::int64_t mask_differs = 0;               // a hit in one frame only
  std::int64_t mask_differs_off_silhouette = 0; // ... where the reference's 3×3 neighbourhood agrees
  std::int64_t common_hits = 0;
  std::int64_t depth_outliers = 0, normal_outliers = 0, rgba_outliers = 0;
  double max_depth_diff = 0;  // over common hits within depth_tol
  double max_normal_deg = 0;  // over common hits within depth_tol
  int max_rgba_diff = 0;      // over common hits within depth_tol

  std::string summary() const {
    std::ostringstream s;
    s << hits_ref << "/" << hits_test << " hits, " << mask_differs << " differ in hit or miss ("
      << mask_differs_off_silhouette << " off the silhouette), depth outliers " << depth_outliers
      << ", max |depth diff| " << max_depth_diff << ", normal outliers " << normal_outliers
      << " (max " << max_normal_deg << " deg), colour outliers " << rgba_outliers << " (max "
      << max_rgba_diff << ")";
    return s.str();
  }

  // Why the frames disagree beyond `limits`, or empty when they agree.
  std::string problem(const FrameAgreementLimits& limits) const {
    const auto allowed = [&](std::int64_t n) {
      return std::max<std::int64_t>(limits.floor, std::int64_t(limits.fraction * double(n)));
    };
    std::string p;
    if (mask_differs_off_silhouette > limits.off_silhouette) p += "hit-or-miss differences off the silhouette; ";
    if (mask_differs > allowed(std::max(hits_ref, hits_test))) p += "too many hit-or-miss differences; ";
    if (depth_outliers > allowed(common_hits)) p += "too many depth outliers; ";
    if (normal_outliers > allowed(common_hits)) p += "too many normal outliers; ";
    if (rgba_outliers > allowed(common_hits)) p += "too many colour outliers; ";
    if (!p.empty()) p += summary();
    return p;
  }
};

// `ref` and `test` must have the same size.
inline FrameAgreement compare_frames(const Frame& ref, const Frame& test, const FrameAgreementLimits& limits) {
  FrameAgreement a;
  const int w = ref.width, h = ref.height;
  a.pixels = std::int64_t(w) * h;
  const auto hit = [](const Frame& f, std::int64_t px) { return std::isfinite(f.depth[px]); };
  const double kDegrees = 180.0 / 3.14159265358979323846;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const std::int64_t px = std::int64_t(r) * w + c;
      const bool hr = hit(ref, px), ht = hit(test, px);
      a.hits_ref += hr;
      a.hits_test += ht;
      if (hr != ht) {
        ++a.mask_differs;
        bool silhouette = false;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int rr = r + dr, cc = c + dc;
            if (rr >= 0 && rr < h && cc >= 0 && cc < w && hit(ref, std::int64_t(rr) * w + cc) != hr)
              silhouette = true;
          }
        a.mask_differs_off_silhouette += !silhouette;
        continue;
      }
      if (!hr) continue;
      ++a.common_hits;
      const double dd = std::abs(double(ref.depth[px]) - double(test.depth[px]));
      if (!(dd <= limits.depth_tol)) {
        ++a.depth_outliers;
        continue;
      }
      a.max_depth_diff = std::max(a.max_depth_diff, dd);
      double dot = 0;
      for (int k = 0; k < 3; ++k) dot += double(ref.normal[3 * px + k]) * double(test.normal[3 * px + k]);
      const double angle = std::acos(std::clamp(dot, -1.0, 1.0)) * kDegrees;
      a.max_normal_deg = std::max(a.max_normal_deg, angle);
      a.normal_outliers += angle > limits.normal_tol_deg;
      int rgba = 0;
      for (int k = 0; k < 4; ++k) rgba = std::max(rgba, std::abs(int(ref.rgba[4 * px + k]) - int(test.rgba[4 * px + k])));
      a.max_rgba_diff = std::max(a.max_rgba_diff, rgba);
      a.rgba_outliers += rgba > limits.rgba_tol;
    }
  return a;
}

} // namespace waveiso
