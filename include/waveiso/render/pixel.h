// One pixel of a frame, the same on every backend: its ray in cell space (the input of
// trace_first_hit) and, from the ray's first hit, its depth, world normal and shaded colour.
// CPU tiles and CUDA threads both call these two functions, so the backends differ only in
// rounding (FMA contraction, powf and the gamma, gamma.h), never in what they compute.
#pragma once

#include <cstdint>

#include "waveiso/math/vec3.h"
#include "waveiso/render/camera.h"
#include "waveiso/render/gamma.h"
#include "waveiso/render/shade.h"
#include "waveiso/render/trace.h"
#include "waveiso/scene/grid.h"

namespace waveiso {

// Per frame: the camera and the map from world to cell space of degree D (DESIGN §1: sample
// (i, j, k) at origin + (i·sx, j·sy, k·sz); cell space adds kCellShift<D>). The ray parameter t
// is shared by world and cell space (both affine in t), so a hit's t is its world depth.
struct PixelRays {
  CameraFrame camera;
  Vec3<float> eye;          // the eye in cell space
  Vec3<double> inv_spacing; // 1 / spacing per axis

  // Unit world direction of pixel (r, c) and the same ray's direction in cell space.
  WAVEISO_HD Vec3<double> world_direction(int r, int c) const { return camera.direction(r, c); }
  WAVEISO_HD Vec3<float> cell_direction(Vec3<double> dw) const {
    return {float(dw.x * inv_spacing.x), float(dw.y * inv_spacing.y), float(dw.z * inv_spacing.z)};
  }
};

template <int D>
WAVEISO_HD inline PixelRays make_pixel_rays(const CameraFrame& camera, Vec3<double> origin,
                                            Vec3<double> inv_spacing) {
  const float shift = float(kCellShift<D>);
  const Vec3<float> eye{float((camera.eye.x - origin.x) * inv_spacing.x) + shift,
                        float((camera.eye.y - origin.y) * inv_spacing.y) + shift,
                        float((camera.eye.z - origin.z) * inv_spacing.z) + shift};
  return {camera, eye, inv_spacing};
}

struct PixelValue {
  float depth;        // world units from the eye, +inf on a miss
  float normal[3];    // world-space unit normal, 0 on a miss
  std::uint8_t rgba[4]; // shaded, gamma 1/2.2; alpha 0 on a miss
};

// The pixel whose world ray direction is dw, from its ray's hit (or miss).
WAVEISO_HD inline PixelValue pixel_value(const RayHit& h, Vec3<double> dw, Vec3<double> inv_spacing,
                                         const Material& material) {
  PixelValue p{__builtin_huge_valf(), {0.0f, 0.0f, 0.0f}, {0, 0, 0, 0}};
  if (!h.hit) return p;
  p.depth = h.t;
  // World gradient: d/dX = d/dx_index / spacing (chain rule).
  Vec3<float> n{float(h.gradient[0] * inv_spacing.x), float(h.gradient[1] * inv_spacing.y),
                float(h.gradient[2] * inv_spacing.z)};
  const float len = length(n);
  const Vec3<float> view{float(dw.x), float(dw.y), float(dw.z)};
  n = len > 0.0f ? (1.0f / len) * n : (-1.0f) * view; // a critical point: face the eye
  p.normal[0] = n.x;
  p.normal[1] = n.y;
  p.normal[2] = n.z;
  const Vec3<float> rgb = shade(n, view, material);
  for (int k = 0; k < 3; ++k) p.rgba[k] = gamma_byte(rgb[k]); // sRGB-ish gamma for display
  p.rgba[3] = 255;
  return p;
}

} // namespace waveiso
