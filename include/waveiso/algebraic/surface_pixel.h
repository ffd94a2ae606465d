// One pixel of a single-surface frame, the same code on every backend: the CPU tiles
// (src/cpu/surface_kernel.h) and the CUDA threads (src/cuda/surface_kernel.cuh) call
// surface_pixel for each of their pixels, so that the backends differ in rounding only (nvcc's
// FMA contraction, powf), never in what they compute.
//
// Per pixel: the ray of its centre (DESIGN §1, as CameraFrame::direction), the screen-bounds cull
// (pixels outside cannot see the box: misses, not traced), the ray in box coordinates, its first
// hit by the method (trace_surface.h), and the pixel from that hit by the volume renderers'
// depth, normal and shading rules (render/pixel.h).
#pragma once

#include "waveiso/algebraic/screen_bounds.h"
#include "waveiso/algebraic/trace_surface.h"
#include "waveiso/render/camera.h"
#include "waveiso/render/pixel.h"

namespace waveiso {

// Per frame, what every pixel reads besides the surface and the method (pointer-free but for
// the frustum form's tables, so a kernel argument as it is).
struct SurfaceRays {
  CameraFrame camera;
  ScreenBounds bounds;
  FrustumView frustum;  // the frustum form's tables (SurfaceFrustumMethod only)
  Vec3<float> eye_box;  // the eye in box coordinates
};

struct SurfacePixel {
  PixelValue value;
  bool hit;
  bool in_box;    // the ray met the box (it had a polynomial to solve)
  int iterations; // root-finder iterations
};

namespace detail {

// The method's first hit along pixel (r, c)'s ray: db its direction in box coordinates,
// frustum_dir its unnormalised frustum direction (whose world length the frustum form needs).
template <SurfaceComposition C, int N, int D, RootFinder F>
WAVEISO_HD inline SurfaceHit trace_pixel(const SurfaceExactMethod<C, N, D, F>& m, const SurfaceView& s,
                                         const SurfaceRays& rays, int, int, Vec3<float> db, Vec3<double>) {
  return m.trace(s, rays.eye_box, db);
}

template <int N, RootFinder F>
WAVEISO_HD inline SurfaceHit trace_pixel(const SurfaceFrustumMethod<N, F>& m, const SurfaceView& s,
                                         const SurfaceRays& rays, int r, int c, Vec3<float> db,
                                         Vec3<double> frustum_dir) {
  return m.trace(s, rays.frustum, r, c, rays.eye_box, db, float(length(frustum_dir)));
}

} // namespace detail

// Pixel (r, c) of the frame that `rays` describes, by `method` (SurfaceExactMethod or
// SurfaceFrustumMethod); level 0 on a hit (a surface has no wavelet levels). ndc_x and ndc_y
// are rays.camera.ndc_x(c) and ndc_y(r), which a CPU tile computes once per column and row.
template <class Method>
WAVEISO_HD inline SurfacePixel surface_pixel(const Method& method, const SurfaceView& s, const SurfaceRays& rays,
                                             const Material& material, int r, int c, double ndc_x, double ndc_y) {
  const Vec3<double> world_units{1.0, 1.0, 1.0}; // the hit's gradient is already a world gradient
  SurfacePixel p{};
  if (!rays.bounds.covers(r, c)) {
    p.value = pixel_value(RayHit{}, Vec3<double>{0.0, 0.0, 0.0}, world_units, material);
    return p;
  }
  const Vec3<double> frustum_dir = rays.camera.through(ndc_x, ndc_y);
  const Vec3<double> dw = normalize(frustum_dir); // = CameraFrame::direction(r, c)
  const Vec3<float> db{float(dw.x * s.inv_half.x), float(dw.y * s.inv_half.y), float(dw.z * s.inv_half.z)};
  const SurfaceHit h = detail::trace_pixel(method, s, rays, r, c, db, frustum_dir);
  RayHit hit;
  hit.hit = h.hit;
  hit.t = h.t;
  for (int a = 0; a < 3; ++a) hit.gradient[a] = h.gradient[a];
  p.value = pixel_value(hit, dw, world_units, material);
  p.hit = h.hit;
  p.in_box = h.in_box;
  p.iterations = h.iterations;
  return p;
}

template <class Method>
WAVEISO_HD inline SurfacePixel surface_pixel(const Method& method, const SurfaceView& s, const SurfaceRays& rays,
                                             const Material& material, int r, int c) {
  return surface_pixel(method, s, rays, material, r, c, rays.camera.ndc_x(c), rays.camera.ndc_y(r));
}

} // namespace waveiso
