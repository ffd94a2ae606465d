#include "frustum_form.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "waveiso/core/binomial.h"

namespace waveiso {

namespace {

// A trivariate polynomial of degree n in each of (u, v, w), in scaled Bernstein form: the product
// of two is the 3-D convolution of their coefficient blocks [SR03].
struct Block {
  int n = 0;
  std::vector<double> c; // [i][j][k], strides (n+1)^2, n+1, 1
  explicit Block(int degree) : n(degree), c(std::size_t(degree + 1) * (degree + 1) * (degree + 1), 0.0) {}
  double& at(int i, int j, int k) { return c[(std::size_t(i) * (n + 1) + j) * (n + 1) + k]; }
  double at(int i, int j, int k) const { return c[(std::size_t(i) * (n + 1) + j) * (n + 1) + k]; }
};

Block convolve(const Block& a, const Block& b) {
  Block r(a.n + b.n);
  for (int i = 0; i <= a.n; ++i)
    for (int j = 0; j <= a.n; ++j)
      for (int k = 0; k <= a.n; ++k) {
        const double x = a.at(i, j, k);
        if (x == 0.0) continue;
        for (int p = 0; p <= b.n; ++p)
          for (int q = 0; q <= b.n; ++q)
            for (int s = 0; s <= b.n; ++s) r.at(i + p, j + q, k + s) += x * b.at(p, q, s);
      }
  return r;
}

// a · 1, with 1 = (1-u+u)(1-v+v)(1-w+w): degree n -> n+1, additions only.
Block elevate(const Block& a) {
  Block r(a.n + 1);
  for (int i = 0; i <= a.n; ++i)
    for (int j = 0; j <= a.n; ++j)
      for (int k = 0; k <= a.n; ++k) {
        const double x = a.at(i, j, k);
        for (int p = 0; p <= 1; ++p)
          for (int q = 0; q <= 1; ++q)
            for (int s = 0; s <= 1; ++s) r.at(i + p, j + q, k + s) += x;
      }
  return r;
}

void add_to(Block& r, const Block& a, double scale = 1.0) {
  for (std::size_t i = 0; i < r.c.size(); ++i) r.c[i] += scale * a.c[i];
}

// f∘p in scaled Bernstein form of degree (d, d, d), p given by its values at the 8 frustum
// corners (the coefficients of a degree-(1, 1, 1) map). Nested as in eq. (3):
//   f∘p = sum_i X^i * sum_j Y^j * H_ij,  H_ij = sum_k a_ijk Z^k · 1^(d-i-j-k),
// so every product is a convolution of blocks and no term is recomputed.
Block frustum_form(const SurfaceView& s, const double (&corner)[2][2][2][3]) {
  const int d = s.degree;
  std::vector<Block> power[3];
  for (int a = 0; a < 3; ++a) {
    Block linear(1);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j)
        for (int k = 0; k < 2; ++k) linear.at(i, j, k) = corner[i][j][k][a];
    Block one(0);
    one.at(0, 0, 0) = 1.0;
    power[a].push_back(one);
    for (int e = 1; e <= s.axis_degree[a]; ++e) power[a].push_back(convolve(power[a].back(), linear));
  }
  // a[i][j][k] from the terms
  double coeff[kMaxAxisDegree + 1][kMaxAxisDegree + 1][kMaxAxisDegree + 1] = {};
  for (int t = 0; t < s.term_count; ++t) coeff[s.terms[t].e[0]][s.terms[t].e[1]][s.terms[t].e[2]] = s.terms[t].a;

  Block g(d);
  for (int i = 0; i <= s.axis_degree[0]; ++i) {
    Block fi(d - i);
    bool any_i = false;
    for (int j = 0; j <= s.axis_degree[1] && i + j <= d; ++j) {
      int top = -1;
      for (int k = 0; k <= s.axis_degree[2]; ++k)
        if (coeff[i][j][k] != 0.0) top = k;
      if (top < 0) continue;
      Block h(0);
      h.at(0, 0, 0) = coeff[i][j][0];
      for (int k = 1; k <= top; ++k) {
        h = elevate(h);
        add_to(h, power[2][k], coeff[i][j][k]);
      }
      while (h.n < d - i - j) h = elevate(h);
      add_to(fi, convolve(power[1][j], h));
      any_i = true;
    }
    if (any_i) add_to(g, convolve(power[0][i], fi));
  }
  return g;
}

// Standard Bernstein basis values B_i^d(x), i = 0..d.
void bernstein_basis(int d, double x, double* out) {
  for (int i = 0; i <= d; ++i) out[i] = binomial(d, i) * std::pow(1.0 - x, d - i) * std::pow(x, i);
}

} // namespace

FrustumForm::FrustumForm(const SurfaceView& s, const CameraFrame& cam, const ScreenBounds& bounds) {
  const int d = s.degree;
  view_.degree = d;
  if (bounds.cols == 0) return; // nothing in view
  FrustumView& v = view_;
  v.col0 = bounds.col0;
  v.row0 = bounds.row0;
  v.cols = bounds.cols;
  v.rows = bounds.rows;
  // The depth range in float, rounded outward so that it holds the box. The rays' parameters
  // are floats too: a box whose depth range spans few of their steps at its distance has no
  // frustum they resolve (its z_far may even equal z_near, and 1 / 0 per ray): an error rather
  // than an empty image.
  const double z_min = std::max(bounds.z_min, 0.0);
  v.z_near = float(z_min);
  v.z_far = float(bounds.z_max);
  if (double(v.z_near) > z_min) v.z_near = std::nextafter(v.z_near, 0.0f);
  if (double(v.z_far) < bounds.z_max) v.z_far = std::nextafter(v.z_far, INFINITY);
  const double step = double(std::nextafter(v.z_far, INFINITY)) - double(v.z_far); // float's, at the far end
  if (!(double(v.z_far) - double(v.z_near) >= 64.0 * step)) {
    char text[240];
    std::snprintf(text, sizeof text, "frustum: the box spans %g of depth at distance %g, below float's resolution "
                  "there (64 steps of %g): render it with method exact", bounds.z_max - z_min, bounds.z_max, step);
    throw std::invalid_argument(text);
  }

  // Frustum corners (u, v, w in {0, 1}) in box coordinates.
  double corner[2][2][2][3];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c) {
        const double z = c ? double(v.z_far) : double(v.z_near);
        const Vec3<double> ray = cam.through(cam.edge_x(v.col0 + a * v.cols), cam.edge_y(v.row0 + b * v.rows));
        const Vec3<double> p = cam.eye + z * ray;
        for (int ax = 0; ax < 3; ++ax) corner[a][b][c][ax] = (p[ax] - double(s.centre[ax])) / double(s.half[ax]);
      }

  // The frustum form b_ijk (standard Bernstein), then the shared tables.
  Block g = frustum_form(s, corner);
  for (int i = 0; i <= d; ++i)
    for (int j = 0; j <= d; ++j)
      for (int k = 0; k <= d; ++k) g.at(i, j, k) /= double(binomial(d, i)) * binomial(d, j) * binomial(d, k);
  const int n = d + 1;
  std::vector<double> basis(n);
  columns_.resize(std::size_t(v.cols) * n * n);
  for (int c = 0; c < v.cols; ++c) {
    bernstein_basis(d, (c + 0.5) / v.cols, basis.data());
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        double e = 0.0;
        for (int i = 0; i < n; ++i) e += g.at(i, j, k) * basis[i];
        columns_[(std::size_t(c) * n + j) * n + k] = float(e);
      }
  }
  row_basis_.resize(std::size_t(v.rows) * n);
  for (int r = 0; r < v.rows; ++r) {
    bernstein_basis(d, (r + 0.5) / v.rows, basis.data());
    for (int j = 0; j < n; ++j) row_basis_[std::size_t(r) * n + j] = float(basis[j]);
  }
}

FrustumView FrustumForm::view() const {
  FrustumView v = view_;
  v.columns = columns_.data();
  v.row_basis = row_basis_.data();
  return v;
}

} // namespace waveiso
