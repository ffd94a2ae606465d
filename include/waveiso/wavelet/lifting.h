// Biorthogonal B-spline wavelets in lifting form (paper §3.5, DESIGN §6), one dimension.
//
// The synthesis scaling function is the centred B-spline of degree D; the wavelets have the
// fewest dual vanishing moments: CDF(2,2) for D = 1, CDF(3,1) for D = 2, CDF(4,2) for D = 3.
// Every filter sums to 1, so a coarse coefficient is on the scale of the samples. Each transform
// is written as lifting steps on the even samples x(2m) and odd samples x(2m+1):
//
//   D = 1   d = x(2m+1) - (x(2m) + x(2m+2))/2               s = x(2m) + (d(m-1) + d(m))/4
//   D = 3   s' = 2x(2m) - (x(2m-1) + x(2m+1))/2
//           d = x(2m+1) - (s'(m) + s'(m+1))/2               s = s' + 3/8·(d(m-1) + d(m))
//   D = 2   s' = (3x(2m) - x(2m-1))/2
//           d = x(2m+1) - (3s'(m) + s'(m+1))/4              s = s' + 2/3·d(m)
//
// which multiply out to the analysis low-passes of DESIGN §6 ([-1,2,6,2,-1]/8, [-1,3,3,-1]/4,
// [3,-12,5,40,5,-12,3]/32). Synthesis runs the steps backwards; with d = 0 it is exactly B-spline
// subdivision (the s' "undo" is the identity, and the even/odd rules are the subdivision masks),
// so a coarse level and its zero-detail refinement are the same function. The last update step
// of each transform (the 1/4, 3/8, 2/3) gives the synthesis wavelet a zero mean; it does not
// change the synthesis scaling function.
//
// Positions. For odd D (primal) coarse node m sits on fine node 2m. For even D (dual) it sits
// half a fine node to the right, at 2m + 1/2, between its pair x(2m), x(2m+1) (DESIGN §6: "pick
// one and keep it"). Either way a coarse cell covers exactly two fine cells in cell space
// (scene/grid.h), which is what lets the octree nest the levels.
//
// Boundaries. Lines are infinite: stored values cover an index window and are extended by
// clamping (coefficients, the convention of DESIGN §1) or by zeros (details). The transform of a
// clamped signal is again constant far enough out, with zero details, so each level stores a
// window kMargin nodes wider than the previous one's image and its own clamp is exact
// (wavelet_hierarchy.h). Perfect reconstruction holds on every stored node.
#pragma once

#include "waveiso/core/config.h"

namespace waveiso::wavelet {

// Nodes each level stores beyond its parent's image (see Boundaries above): the window of a
// level is [-kMargin, hi] per axis.
inline constexpr int kMargin = 4;

// floor(a / 2) for negative a too.
WAVEISO_HD constexpr int half_floor(int a) { return (a >= 0) ? a / 2 : -((1 - a) / 2); }

// A stored window [lo, lo + n) of a line, read with the clamp or zero extension.
template <class T>
struct ClampedLine {
  const T* v;
  int lo, n;
  WAVEISO_HD T operator()(int i) const {
    i -= lo;
    return v[i < 0 ? 0 : (i >= n ? n - 1 : i)];
  }
};
template <class T>
struct ZeroLine {
  const T* v;
  int lo, n;
  WAVEISO_HD T operator()(int i) const {
    i -= lo;
    return (i < 0 || i >= n) ? T(0) : v[i];
  }
};

// Analysis of fine line x into the coarse value s(m) and detail d(m) of one coarse node m.
template <int D, class T, class Line>
WAVEISO_HD inline void analyze_node(const Line& x, int m, T& s, T& d) {
  static_assert(D >= 1 && D <= 3, "degree 1, 2 or 3");
  if constexpr (D == 1) {
    auto det = [&](int q) { return x(2 * q + 1) - T(0.5) * (x(2 * q) + x(2 * q + 2)); };
    d = det(m);
    s = x(2 * m) + T(0.25) * (det(m - 1) + d);
  } else if constexpr (D == 3) {
    auto sp = [&](int q) { return T(2) * x(2 * q) - T(0.5) * (x(2 * q - 1) + x(2 * q + 1)); };
    auto det = [&](int q) { return x(2 * q + 1) - T(0.5) * (sp(q) + sp(q + 1)); };
    d = det(m);
    s = sp(m) + T(0.375) * (det(m - 1) + d);
  } else {
    auto sp = [&](int q) { return T(1.5) * x(2 * q) - T(0.5) * x(2 * q - 1); };
    d = x(2 * m + 1) - T(0.25) * (T(3) * sp(m) + sp(m + 1));
    s = sp(m) + T(2) / T(3) * d;
  }
}

// Synthesis of fine node j from coarse line s and detail line d (the inverse of analyze_node).
template <int D, class T, class SLine, class DLine>
WAVEISO_HD inline T synthesize_node(const SLine& s, const DLine& d, int j) {
  static_assert(D >= 1 && D <= 3, "degree 1, 2 or 3");
  const int m = half_floor(j);
  const bool odd = (j - 2 * m) == 1;
  if constexpr (D == 1) {
    auto sp = [&](int q) { return s(q) - T(0.25) * (d(q - 1) + d(q)); };
    return odd ? d(m) + T(0.5) * (sp(m) + sp(m + 1)) : sp(m);
  } else if constexpr (D == 3) {
    auto sp = [&](int q) { return s(q) - T(0.375) * (d(q - 1) + d(q)); };
    auto od = [&](int q) { return d(q) + T(0.5) * (sp(q) + sp(q + 1)); };
    return odd ? od(m) : T(0.5) * sp(m) + T(0.25) * (od(m - 1) + od(m));
  } else {
    auto sp = [&](int q) { return s(q) - T(2) / T(3) * d(q); };
    auto od = [&](int q) { return d(q) + T(0.25) * (T(3) * sp(q) + sp(q + 1)); };
    return odd ? od(m) : (T(2) * sp(m) + od(m - 1)) / T(3);
  }
}

// The synthesis as a gather filter: x(j) = Σ_m h[j - 2m] s(m) + g[j - 2m] d(m), taps
// t = j - 2m in [kTapLo, kTapHi] (zero outside). This is the form chunked reconstruction uses
// (paper §3.5: gathering, not scattering); the taps are the impulse responses of
// synthesize_node, so the two forms are the same transform by construction.
inline constexpr int kTapLo = -4, kTapHi = 5, kTaps = kTapHi - kTapLo + 1;

template <class T>
struct SynthesisTaps {
  T h[kTaps], g[kTaps]; // index t - kTapLo
  int lo, hi;           // the smallest window [lo, hi] holding every non-zero tap
};

template <int D, class T>
inline SynthesisTaps<T> synthesis_taps() {
  struct Impulse {
    T operator()(int i) const { return i == 0 ? T(1) : T(0); }
  };
  struct Zero {
    T operator()(int) const { return T(0); }
  };
  SynthesisTaps<T> f{};
  f.lo = kTapHi;
  f.hi = kTapLo;
  for (int t = kTapLo; t <= kTapHi; ++t) {
    f.h[t - kTapLo] = synthesize_node<D, T>(Impulse{}, Zero{}, t); // s = δ at m = 0
    f.g[t - kTapLo] = synthesize_node<D, T>(Zero{}, Impulse{}, t); // d = δ at m = 0
    if (f.h[t - kTapLo] != T(0) || f.g[t - kTapLo] != T(0)) {
      f.lo = t < f.lo ? t : f.lo;
      f.hi = t > f.hi ? t : f.hi;
    }
  }
  return f;
}

} // namespace waveiso::wavelet
