// The pinhole camera of DESIGN §1, exactly: eye, target, up, vertical field of view in degrees,
// width × height pixels; pixel (row r, column c), row 0 at the top, shoots its centre ray.
#pragma once

#include <cmath>

#include "waveiso/math/vec3.h"

namespace waveiso {

struct Camera {
  Vec3<double> eye, target, up;
  double fov_y_degrees;
  int width, height;
};

// The camera's orthonormal frame and image-plane scales, computed once per frame.
struct CameraFrame {
  Vec3<double> eye, forward, right, up; // right = normalize(forward × up), up = right × forward
  double scale_x, scale_y;              // tan(fov_y/2)·W/H and tan(fov_y/2)
  int width, height;

  // Unit world-space direction of pixel (r, c)'s centre ray.
  WAVEISO_HD Vec3<double> direction(int r, int c) const { return normalize(through(ndc_x(c), ndc_y(r))); }

  // direction()'s parts, for callers that share them: the image-plane coordinates of column c
  // and row r (a tile computes each once, not per pixel: two divisions), and the unnormalised
  // ray through image-plane point (x, y), whose length is the world distance per unit of depth.
  WAVEISO_HD double ndc_x(int c) const { return edge_x(c + 0.5); }
  WAVEISO_HD double ndc_y(int r) const { return edge_y(r + 0.5); }
  // The image-plane coordinates of any point of the image, in pixels: x from the left edge
  // (0..width), y from the top (0..height); pixel edges for cones and frusta of pixel blocks.
  WAVEISO_HD double edge_x(double x) const { return (x / width * 2.0 - 1.0) * scale_x; }
  WAVEISO_HD double edge_y(double y) const { return (1.0 - y / height * 2.0) * scale_y; }
  WAVEISO_HD Vec3<double> through(double x, double y) const { return forward + x * right + y * up; }
};

// Why a camera cannot be used, or nullptr when it can: a degenerate camera (eye = target, up
// parallel to the view direction, fov outside (0, 180), non-finite values, empty image) is an
// input error that callers turn into a clear message.
inline const char* camera_problem(const Camera& cam) {
  const double v[] = {cam.eye.x,    cam.eye.y,    cam.eye.z,   cam.target.x,     cam.target.y,
                      cam.target.z, cam.up.x,     cam.up.y,    cam.up.z,         cam.fov_y_degrees};
  for (double x : v)
    if (!std::isfinite(x)) return "camera has a non-finite coordinate or field of view";
  if (cam.width <= 0 || cam.height <= 0) return "image size must be positive";
  if (!(cam.fov_y_degrees > 0.0 && cam.fov_y_degrees < 180.0)) return "fov_y must be in (0, 180) degrees";
  const Vec3<double> view = cam.target - cam.eye;
  if (!(length(view) > 0.0)) return "eye and target coincide";
  if (!(length(cam.up) > 0.0)) return "up vector is zero";
  const Vec3<double> f = normalize(view);
  if (!(length(cross(f, normalize(cam.up))) > 1e-9)) return "up is parallel to the view direction";
  return nullptr;
}

// Precondition: camera_problem(cam) == nullptr.
inline CameraFrame make_camera_frame(const Camera& cam) {
  CameraFrame f{};
  f.eye = cam.eye;
  f.forward = normalize(cam.target - cam.eye);
  f.right = normalize(cross(f.forward, cam.up));
  f.up = cross(f.right, f.forward);
  const double pi = 3.14159265358979323846;
  f.scale_y = std::tan(cam.fov_y_degrees * pi / 360.0);
  f.scale_x = f.scale_y * cam.width / cam.height;
  f.width = cam.width;
  f.height = cam.height;
  return f;
}

} // namespace waveiso
