#include "surface.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "waveiso/core/binomial.h"

namespace waveiso {

namespace {

constexpr int kN = kMaxAxisDegree + 1; // extent of the dense work arrays
using Dense = double[kN][kN][kN];

std::string exponents(int i, int j, int k) {
  return "x^" + std::to_string(i) + " y^" + std::to_string(j) + " z^" + std::to_string(k);
}

// Apply the 1-D linear map out[l] = sum_e M[e][l] in[e] along `axis` of a (in place).
void transform_axis(Dense& a, int axis, const double (&M)[kN][kN]) {
  for (int p = 0; p < kN; ++p) {
    for (int q = 0; q < kN; ++q) {
      double in[kN], out[kN] = {};
      for (int e = 0; e < kN; ++e) in[e] = axis == 0 ? a[e][p][q] : axis == 1 ? a[p][e][q] : a[p][q][e];
      for (int e = 0; e < kN; ++e)
        for (int l = 0; l < kN; ++l) out[l] += M[e][l] * in[e];
      for (int l = 0; l < kN; ++l) (axis == 0 ? a[l][p][q] : axis == 1 ? a[p][l][q] : a[p][q][l]) = out[l];
    }
  }
}

// x = c + h·x_n:  x^e = sum_l C(e,l) c^(e-l) h^l x_n^l.
void to_box_coordinates(Dense& a, int axis, double c, double h) {
  double M[kN][kN] = {};
  for (int e = 0; e < kN; ++e)
    for (int l = 0; l <= e; ++l) M[e][l] = binomial(e, l) * std::pow(c, e - l) * std::pow(h, l);
  transform_axis(a, axis, M);
}

} // namespace

AlgebraicSurface::AlgebraicSurface(const double* coefficients, const int (&shape)[3], Vec3<double> lo,
                                   Vec3<double> hi)
    : lo_(lo), hi_(hi) {
  const char* axis = "xyz";
  for (int a = 0; a < 3; ++a) {
    if (shape[a] < 1 || shape[a] > kN)
      throw std::invalid_argument(std::string("degree in ") + axis[a] + " must be 0.." +
                                  std::to_string(kMaxAxisDegree) + ", got " + std::to_string(shape[a] - 1));
    if (!(std::isfinite(lo[a]) && std::isfinite(hi[a]) && lo[a] < hi[a] && std::isfinite(hi[a] - lo[a])))
      throw std::invalid_argument(std::string("box along ") + axis[a] + " must be finite with lo < hi, got [" +
                                  std::to_string(lo[a]) + ", " + std::to_string(hi[a]) + "]");
  }
  Dense a = {};
  for (int i = 0; i < shape[0]; ++i)
    for (int j = 0; j < shape[1]; ++j)
      for (int k = 0; k < shape[2]; ++k) {
        const double c = coefficients[(i * shape[1] + j) * shape[2] + k];
        if (!std::isfinite(c)) throw std::invalid_argument("coefficient of " + exponents(i, j, k) + " is not finite");
        a[i][j][k] = c;
      }

  // Box coordinates, then the largest coefficient scaled to 1.
  auto view = std::make_shared<SurfaceView>();
  SurfaceView& v = *view;
  for (int ax = 0; ax < 3; ++ax) {
    const double c = 0.5 * (lo[ax] + hi[ax]), h = 0.5 * (hi[ax] - lo[ax]);
    to_box_coordinates(a, ax, c, h);
    v.centre[ax] = float(c);
    v.half[ax] = float(h);
    v.inv_half[ax] = float(1.0 / h);
    if (!(std::isfinite(v.centre[ax]) && std::isnormal(v.half[ax]) && std::isnormal(v.inv_half[ax])))
      throw std::invalid_argument(std::string("box along ") + axis[ax] + " is beyond float's range: [" +
                                  std::to_string(lo[ax]) + ", " + std::to_string(hi[ax]) + "]");
  }
  double big = 0;
  bool finite = true; // (std::max would drop a NaN)
  for (auto& plane : a)
    for (auto& row : plane)
      for (double c : row) {
        finite = finite && std::isfinite(c);
        big = std::max(big, std::abs(c));
      }
  if (!finite || !std::isfinite(big)) throw std::invalid_argument("coefficients overflow in box coordinates");
  if (big == 0) throw std::invalid_argument("the polynomial is zero: it defines no surface");
  scale_ = 1.0 / big;

  // Float coefficients, their masks and the terms (sorted by total degree).
  for (int m = 0; m <= kMaxSurfaceDegree; ++m) {
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j < kN; ++j) {
        const int k = m - i - j;
        if (k < 0 || k >= kN) continue;
        const float c = float(a[i][j][k] / big);
        if (c == 0.0f) continue;
        v.power[i][j][k] = c;
        v.k_mask[i][j] = std::uint8_t(v.k_mask[i][j] | (1u << k));
        v.row_mask = std::uint8_t(v.row_mask | (1u << i));
        v.degree_mask |= 1u << m;
        if (i < 4 && j < 4 && k < 4) v.term_mask |= std::uint64_t(1) << term_bit(i, j, k);
        v.terms[v.term_count++] = {c, {std::uint8_t(i), std::uint8_t(j), std::uint8_t(k)}};
        v.degree = m;
        v.axis_degree[0] = std::max(v.axis_degree[0], i);
        v.axis_degree[1] = std::max(v.axis_degree[1], j);
        v.axis_degree[2] = std::max(v.axis_degree[2], k);
      }
  }
  if (v.degree == 0)
    throw std::invalid_argument("the polynomial is constant in the box (in float precision): it defines no surface");

  v.tensor_degree = std::max({v.axis_degree[0], v.axis_degree[1], v.axis_degree[2]});
  view_ = std::move(view);
}

} // namespace waveiso
