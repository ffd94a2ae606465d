// Blinn–Phong shading with a headlight (the light sits at the eye), two-sided: a surface seen
// from inside (endoscopy views) is lit like one seen from outside, in a second colour.
#pragma once

#include <cmath>

#include "waveiso/math/vec3.h"
#include "waveiso/core/scalar.h"

namespace waveiso {

struct Material {
  Vec3<float> front{0.90f, 0.78f, 0.62f}; // facing the eye with the gradient (value increases away)
  Vec3<float> back{0.55f, 0.70f, 0.90f};
  float ambient = 0.12f, diffuse = 0.78f, specular = 0.35f, shininess = 40.0f;
};

// normal: unit normal (direction of increasing value); view: unit direction from the eye.
// Returns linear RGB in [0, 1].
WAVEISO_HD inline Vec3<float> shade(Vec3<float> normal, Vec3<float> view, const Material& m) {
  float ndl = -dot(normal, view); // headlight: L = -view
  const bool front = ndl < 0.0f;  // the gradient points away from the eye: outside of a blob
  ndl = fabsf(ndl);
  const Vec3<float> base = front ? m.front : m.back;
  const float spec = m.specular * powf(ndl, m.shininess); // H = L for a headlight
  const float k = m.ambient + m.diffuse * ndl;
  return {min_value(base.x * k + spec, 1.0f), min_value(base.y * k + spec, 1.0f), min_value(base.z * k + spec, 1.0f)};
}

} // namespace waveiso
