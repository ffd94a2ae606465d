#include "wavelet_transform.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "dispatch.h"
#include "waveiso/wavelet/lifting.h"

namespace waveiso {

using wavelet::ClampedLine;
using wavelet::ZeroLine;

NodeGrid NodeGrid::zeros(const int (&hi)[3]) {
  NodeGrid g;
  for (int a = 0; a < 3; ++a) g.hi[a] = hi[a];
  g.v.assign(static_cast<std::size_t>(g.size(0)) * g.size(1) * g.size(2), 0.0);
  return g;
}

NodeGrid level0_nodes(const Volume& volume) {
  const int hi[3] = {volume.size(0) - 1 + kWaveletMargin, volume.size(1) - 1 + kWaveletMargin,
                     volume.size(2) - 1 + kWaveletMargin};
  NodeGrid g = NodeGrid::zeros(hi);
  const CoefficientGrid c = volume.grid();
  for (int k = -kWaveletMargin; k <= hi[2]; ++k)
    for (int j = -kWaveletMargin; j <= hi[1]; ++j)
      for (int i = -kWaveletMargin; i <= hi[0]; ++i) {
        const int ci = std::clamp(i, 0, c.n[0] - 1), cj = std::clamp(j, 0, c.n[1] - 1),
                  ck = std::clamp(k, 0, c.n[2] - 1);
        g.at(i, j, k) = *c.at(ci, cj, ck);
      }
  return g;
}

namespace {

// Calls step(line, p) for every line of `in` along `axis` (p: the line's position on the other
// two axes, whose windows are the same in input and output), with the line gathered into a
// contiguous buffer (the y and z lines are strided).
template <class Step>
void for_each_line(const NodeGrid& in, int axis, Step&& step) {
  const int n_in = in.size(axis);
  std::vector<double> line(static_cast<std::size_t>(n_in));
  int lo[3] = {-kWaveletMargin, -kWaveletMargin, -kWaveletMargin};
  int hi[3] = {in.hi[0], in.hi[1], in.hi[2]};
  lo[axis] = hi[axis] = 0; // iterate over the other two axes only
  int p[3];
  for (p[2] = lo[2]; p[2] <= hi[2]; ++p[2])
    for (p[1] = lo[1]; p[1] <= hi[1]; ++p[1])
      for (p[0] = lo[0]; p[0] <= hi[0]; ++p[0]) {
        int q[3] = {p[0], p[1], p[2]};
        for (int t = 0; t < n_in; ++t) {
          q[axis] = t - kWaveletMargin;
          line[static_cast<std::size_t>(t)] = in.at(q[0], q[1], q[2]);
        }
        step(line.data(), p);
      }
}

template <int D>
void analyze_axis(const NodeGrid& in, int axis, NodeGrid& low, NodeGrid& high) {
  const int n_in = in.size(axis);
  for_each_line(in, axis, [&](const double* line, const int (&p)[3]) {
    const ClampedLine<double> x{line, -kWaveletMargin, n_in};
    int q[3] = {p[0], p[1], p[2]};
    for (int m = -kWaveletMargin; m <= low.hi[axis]; ++m) {
      q[axis] = m;
      double s, d;
      wavelet::analyze_node<D, double>(x, m, s, d);
      low.at(q[0], q[1], q[2]) = s;
      high.at(q[0], q[1], q[2]) = d;
    }
  });
}

template <int D>
void synthesize_axis(const NodeGrid& low, const NodeGrid& high, int axis, NodeGrid& out) {
  const int n_in = low.size(axis);
  std::vector<double> hline(static_cast<std::size_t>(n_in));
  for_each_line(low, axis, [&](const double* line, const int (&p)[3]) {
    int q[3] = {p[0], p[1], p[2]};
    for (int t = 0; t < n_in; ++t) {
      q[axis] = t - kWaveletMargin;
      hline[static_cast<std::size_t>(t)] = high.at(q[0], q[1], q[2]);
    }
    const ClampedLine<double> s{line, -kWaveletMargin, n_in};
    const ZeroLine<double> d{hline.data(), -kWaveletMargin, n_in};
    for (int j = -kWaveletMargin; j <= out.hi[axis]; ++j) {
      q[axis] = j;
      out.at(q[0], q[1], q[2]) = wavelet::synthesize_node<D, double>(s, d, j);
    }
  });
}

template <int D>
Subbands analyze_d(const NodeGrid& fine) {
  int chi[3];
  for (int a = 0; a < 3; ++a) chi[a] = coarse_hi(fine.hi[a]);
  // x: fine -> (L, H) on (coarse x, fine y, fine z); then y; then z.
  const int hx[3] = {chi[0], fine.hi[1], fine.hi[2]}, hy[3] = {chi[0], chi[1], fine.hi[2]};
  NodeGrid x[2] = {NodeGrid::zeros(hx), NodeGrid::zeros(hx)};
  analyze_axis<D>(fine, 0, x[0], x[1]);
  NodeGrid y[4];
  for (int b = 0; b < 2; ++b) {
    y[b] = NodeGrid::zeros(hy);
    y[b | 2] = NodeGrid::zeros(hy);
    analyze_axis<D>(x[b], 1, y[b], y[b | 2]);
  }
  Subbands out;
  for (int b = 0; b < 4; ++b) {
    out[b] = NodeGrid::zeros(chi);
    out[b | 4] = NodeGrid::zeros(chi);
    analyze_axis<D>(y[b], 2, out[b], out[b | 4]);
  }
  return out;
}

template <int D>
NodeGrid synthesize_d(const Subbands& bands, const int (&fine_hi)[3]) {
  const int* chi = bands[0].hi;
  const int hy[3] = {chi[0], chi[1], fine_hi[2]}, hx[3] = {chi[0], fine_hi[1], fine_hi[2]};
  NodeGrid y[4];
  for (int b = 0; b < 4; ++b) {
    y[b] = NodeGrid::zeros(hy);
    synthesize_axis<D>(bands[b], bands[b | 4], 2, y[b]);
  }
  NodeGrid x[2];
  for (int b = 0; b < 2; ++b) {
    x[b] = NodeGrid::zeros(hx);
    synthesize_axis<D>(y[b], y[b | 2], 1, x[b]);
  }
  NodeGrid out = NodeGrid::zeros(fine_hi);
  synthesize_axis<D>(x[0], x[1], 0, out);
  return out;
}

} // namespace

Subbands analyze(const NodeGrid& fine, int degree) {
  return with_degree(degree, [&](auto d) { return analyze_d<d.value>(fine); });
}

NodeGrid synthesize(const Subbands& bands, int degree, const int (&fine_hi)[3]) {
  return with_degree(degree, [&](auto d) { return synthesize_d<d.value>(bands, fine_hi); });
}

} // namespace waveiso
