// A minimal 3-vector for rays and cameras (host and device).
#pragma once

#include <cmath>

#include "waveiso/core/config.h"

namespace waveiso {

template <class T>
struct Vec3 {
  T x, y, z;
  WAVEISO_HD constexpr T operator[](int a) const { return a == 0 ? x : (a == 1 ? y : z); }
  WAVEISO_HD constexpr T& operator[](int a) { return a == 0 ? x : (a == 1 ? y : z); }
};

template <class T> WAVEISO_HD constexpr Vec3<T> operator+(Vec3<T> a, Vec3<T> b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
template <class T> WAVEISO_HD constexpr Vec3<T> operator-(Vec3<T> a, Vec3<T> b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
template <class T> WAVEISO_HD constexpr Vec3<T> operator*(T s, Vec3<T> a) { return {s * a.x, s * a.y, s * a.z}; }
template <class T> WAVEISO_HD constexpr T dot(Vec3<T> a, Vec3<T> b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <class T> WAVEISO_HD constexpr Vec3<T> cross(Vec3<T> a, Vec3<T> b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class T> WAVEISO_HD WAVEISO_INLINE T length(Vec3<T> a) { return std::sqrt(dot(a, a)); }
template <class T> WAVEISO_HD WAVEISO_INLINE Vec3<T> normalize(Vec3<T> a) { return (T(1) / length(a)) * a; }

} // namespace waveiso
