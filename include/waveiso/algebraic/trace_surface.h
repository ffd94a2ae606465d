// The first hit of one ray with a single algebraic surface (DESIGN §1 camera and depth, §4 first
// root and normal), by our method or by the frustum form [RS08]. Same code on CPU and GPU.
//
// Rays arrive in box coordinates (surface.h): origin ob, direction db = unit world direction /
// half, so that the ray parameter t is the world distance from the eye in both spaces.
//
//   SurfaceExactMethod<C, N, D, F>  clip to the box, compose f along the clipped segment
//                                 (compose_surface.h, method C, degree N), first root with F.
//   SurfaceFrustumMethod<N, F>    clip to the box, read the ray's polynomial from the frustum
//                                 form (frustum.h), restrict it to the clipped segment, first
//                                 root with F.
// Both report t in [t0, t1] and the analytic gradient of f there (never a difference quotient).
#pragma once

#include "waveiso/algebraic/compose_surface.h"
#include "waveiso/algebraic/frustum.h"
#include "waveiso/algebraic/surface.h"
#include "waveiso/roots/first_root.h"

namespace waveiso {

struct SurfaceHit {
  bool hit = false;
  bool in_box = false;           // the ray meets the box (it had a polynomial to solve)
  float t = 0.0f;                // world distance from the eye along the unit ray
  float gradient[3] = {0, 0, 0}; // world-space gradient of f at the hit (box-coordinate scale)
  int iterations = 0;            // root-finder iterations (each finder's own unit)
};

namespace detail {

// Into [-1, 1] against rounding (comparisons, not fminf/fmaxf: those are library calls on x86-64).
WAVEISO_HD inline float clamp_range(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
WAVEISO_HD inline float clamp_unit(float x) { return clamp_range(x, -1.0f, 1.0f); }

// The hit at ray parameter t with the finder's iteration count.
WAVEISO_HD inline SurfaceHit surface_hit(const SurfaceView& s, Vec3<float> ob, Vec3<float> db, float t,
                                         int iterations) {
  const Vec3<float> p{clamp_unit(ob.x + t * db.x), clamp_unit(ob.y + t * db.y), clamp_unit(ob.z + t * db.z)};
  const SurfaceGradient v = evaluate_surface(s, p);
  SurfaceHit h;
  h.hit = h.in_box = true;
  h.t = t;
  for (int a = 0; a < 3; ++a) h.gradient[a] = v.gradient[a] * s.inv_half[a]; // chain rule
  h.iterations = iterations;
  return h;
}

// A ray that met the box and has no root there.
WAVEISO_HD inline SurfaceHit surface_miss(int iterations) {
  SurfaceHit h;
  h.in_box = true;
  h.iterations = iterations;
  return h;
}

} // namespace detail

// Composition C of degree N for a surface of tensor degree D (kTensor: N == 3D). D = 0 with
// kHomogeneous: any tensor degree, composed with run-time loop bounds (the CPU takes it for
// tensor degrees above kMaxUnrolledDegree; the CUDA backend also for the total degrees below 3D
// of the smaller ones, which it does not unroll).
template <SurfaceComposition C, int N, int D, RootFinder F>
struct SurfaceExactMethod {
  static_assert(C == SurfaceComposition::kHomogeneous || N == 3 * D);
  static constexpr int kDegree = N;
  RootOptions<float> roots;

  // Precondition: N == composed_degree(C, s), and D == s.tensor_degree or D == 0.
  WAVEISO_HD SurfaceHit trace(const SurfaceView& s, Vec3<float> ob, Vec3<float> db) const {
    float t0, t1;
    if (!clip_to_unit_box(ob, db, 0.0f, t0, t1)) return {};
    float p0[3], p1[3];
    for (int a = 0; a < 3; ++a) {
      p0[a] = detail::clamp_unit(ob[a] + t0 * db[a]);
      p1[a] = detail::clamp_unit(ob[a] + t1 * db[a]);
    }
    Bernstein<N, float> g;
    using H = SurfaceComposition;
    if constexpr (C == H::kHomogeneous && D == 0) g = unscale(compose_homogeneous_dynamic<N, float>(s, p0, p1));
    else if constexpr (C == H::kHomogeneous) g = unscale(compose_homogeneous<N, D, float>(s, p0, p1));
    else if constexpr (D <= kMaxUnrolledDegree) g = unscale(compose_tensor<D, float>(s, p0, p1));
    else g = unscale(compose_tensor_dynamic<D, float>(s, p0, p1));
    const RootResult<float> r = find_first_root_on<F>(g, t0, t1, roots);
    if (!r.hit()) return detail::surface_miss(r.iterations);
    return detail::surface_hit(s, ob, db, r.s, r.iterations);
  }
};

template <int N, RootFinder F>
struct SurfaceFrustumMethod {
  static constexpr int kDegree = N;
  RootOptions<float> roots;

  // Pixel (r, c)'s ray; ray_length = |forward + ndc_x right + ndc_y up|, the world length of the
  // pixel's frustum direction per unit of depth, so that t = depth · ray_length.
  // Precondition: N == fv.degree.
  WAVEISO_HD SurfaceHit trace(const SurfaceView& s, const FrustumView& fv, int r, int c,
                              Vec3<float> ob, Vec3<float> db, float ray_length) const {
    float t0, t1;
    if (!fv.covers(r, c) || !clip_to_unit_box(ob, db, 0.0f, t0, t1)) return {};
    const float inv_depth = 1.0f / (ray_length * (fv.z_far - fv.z_near));
    const float w0 = detail::clamp_range((t0 - fv.z_near * ray_length) * inv_depth, 0.0f, 1.0f);
    const float w1 = detail::clamp_range((t1 - fv.z_near * ray_length) * inv_depth, w0, 1.0f);
    const Bernstein<N, float> g = restrict_to(frustum_ray_polynomial<N>(fv, r, c), w0, w1);
    const RootResult<float> res = find_first_root_on<F>(g, t0, t1, roots);
    if (!res.hit()) return detail::surface_miss(res.iterations);
    return detail::surface_hit(s, ob, db, res.s, res.iterations);
  }
};

} // namespace waveiso
