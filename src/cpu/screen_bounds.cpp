#include "screen_bounds.h"

#include <algorithm>
#include <cmath>

namespace waveiso {

ScreenBounds screen_bounds(const SurfaceView& s, const CameraFrame& cam) {
  ScreenBounds b;
  double c_min = INFINITY, c_max = -INFINITY, r_min = INFINITY, r_max = -INFINITY;
  b.z_min = INFINITY;
  b.z_max = -INFINITY;
  bool all_in_front = true;
  for (int corner = 0; corner < 8; ++corner) {
    Vec3<double> p;
    for (int a = 0; a < 3; ++a) p[a] = double(s.centre[a]) + ((corner >> a) & 1 ? 1.0 : -1.0) * double(s.half[a]);
    const Vec3<double> rel = p - cam.eye;
    const double z = dot(rel, cam.forward);
    b.z_min = std::min(b.z_min, z);
    b.z_max = std::max(b.z_max, z);
    if (!(z > 0.0)) {
      all_in_front = false;
      continue;
    }
    // pixel-centre coordinates (c + 0.5, r + 0.5) of the corner's image (DESIGN §1 inverted)
    const double cx = (dot(rel, cam.right) / z / cam.scale_x + 1.0) * 0.5 * cam.width;
    const double ry = (1.0 - dot(rel, cam.up) / z / cam.scale_y) * 0.5 * cam.height;
    c_min = std::min(c_min, cx);
    c_max = std::max(c_max, cx);
    r_min = std::min(r_min, ry);
    r_max = std::max(r_max, ry);
  }
  if (!(b.z_max > 0.0)) return b; // the box is behind the eye
  int col_lo = 0, col_hi = cam.width - 1, row_lo = 0, row_hi = cam.height - 1;
  if (all_in_front) {
    // A corner barely in front of the eye has an image far beyond any int: clamp to just past
    // the image in double first, so that the conversions below are exact.
    const auto pixel = [](double v, int n) { return int(std::clamp(v, -2.0, double(n) + 2.0)); };
    col_lo = std::max(col_lo, pixel(std::floor(c_min - 0.5), cam.width) - 1);
    col_hi = std::min(col_hi, pixel(std::ceil(c_max - 0.5), cam.width) + 1);
    row_lo = std::max(row_lo, pixel(std::floor(r_min - 0.5), cam.height) - 1);
    row_hi = std::min(row_hi, pixel(std::ceil(r_max - 0.5), cam.height) + 1);
  }
  if (col_hi < col_lo || row_hi < row_lo) return b;
  b.col0 = col_lo;
  b.row0 = row_lo;
  b.cols = col_hi - col_lo + 1;
  b.rows = row_hi - row_lo + 1;
  return b;
}

} // namespace waveiso
