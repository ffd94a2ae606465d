// A single algebraic surface ready to render (paper §4.1): f(x, y, z) = sum c[i][j][k] x^i y^j z^k
// in world coordinates, and the box it is rendered in. Builds the per-ray SurfaceView
// (waveiso/algebraic/surface.h) once: f in box coordinates, normalised, as dense coefficients
// with their masks and as a list of terms. All of that is computed in double and rounded to
// float once, at the end.
#pragma once

#include <memory>

#include "waveiso/algebraic/surface.h"
#include "waveiso/math/vec3.h"

namespace waveiso {

class AlgebraicSurface {
 public:
  // coefficients: dense c[i][j][k] (C order, k fastest) of extents shape[0..2] = (highest exponent
  // of x, y, z) + 1, each 1..kMaxAxisDegree+1; box [lo, hi]. Throws std::invalid_argument for a
  // bad extent, a NaN/Inf coefficient (naming its exponents), a box that is empty or not finite
  // along an axis or beyond float's range, coefficients that overflow in box coordinates, or a
  // polynomial that is constant (it has no surface), also after its normalised coefficients
  // are rounded to float.
  AlgebraicSurface(const double* coefficients, const int (&shape)[3], Vec3<double> lo, Vec3<double> hi);

  const SurfaceView& view() const { return *view_; }
  int degree() const { return view_->degree; }
  Vec3<double> lo() const { return lo_; }
  Vec3<double> hi() const { return hi_; }
  // The view's f is scale() · f(world) at the same point (up to its float rounding).
  double scale() const { return scale_; }

 private:
  std::shared_ptr<const SurfaceView> view_; // 4 KiB: on the heap, shared by copies
  Vec3<double> lo_, hi_;
  double scale_ = 1.0;
};

} // namespace waveiso
