// NumPy arrays in and out of the extension.
//
// Inputs are taken as untyped read-only CPU arrays (InputArray) so that nanobind never converts
// them silently: dtype and shape are checked here, with messages that name the argument and the
// expected and found values. The compute loops then read plain C-contiguous memory of the
// compute type; an input that already is exactly that is used in place (zero copies), anything
// else (a strided view, float64 data for a float32 computation) is converted once, before any
// loop runs and outside every timed region.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

namespace waveiso::python {

namespace nb = nanobind;

using InputArray = nb::ndarray<nb::ro, nb::device::cpu>;

template <class T>
using OutputArray = nb::ndarray<nb::numpy, T>;

// The floating-point types the extension computes in.
enum class ScalarType { kFloat32, kFloat64 };

// Whether the elements lie in C order without gaps (strides in elements, as DLPack gives them).
bool is_c_contiguous(const InputArray& a);

// numpy's name of an array's dtype ("float32", "uint8", ...).
std::string dtype_name(const InputArray& a);

// The dtype of an input array, which must be float32 or float64; TypeError otherwise.
ScalarType float_type_of(const InputArray& a, std::string_view name);

// A numpy dtype-like (numpy.float32, "float64", numpy.dtype(...)) that must name float32 or
// float64; TypeError otherwise.
ScalarType parse_dtype(nb::handle dtype);

// "(10, 4, 4, 4)"
std::string shape_string(const InputArray& a);

// Shape check. `expected` lists the extents, kAnyExtent for a free one (printed as n); `context`
// is appended to the message, e.g. "for degree 3".
inline constexpr int64_t kAnyExtent = -1;
void require_shape(const InputArray& a, std::string_view name,
                   std::initializer_list<int64_t> expected, std::string_view context = {});

// ValueError naming the first row of a (rows x cols) table that holds a NaN or an infinity.
template <class T>
void require_finite_rows(const T* data, size_t rows, size_t cols, std::string_view name);

void require_finite(double value, std::string_view name);

// C-contiguous data of type T with the shape of `a` (a float32 or float64 array, see
// float_type_of): borrowed from `a` when it already is exactly that, converted once otherwise.
// `a` must outlive this object.
template <class T>
class ContiguousInput {
 public:
  explicit ContiguousInput(const InputArray& a);
  const T* data() const { return m_data; }

 private:
  std::vector<T> m_copy;
  const T* m_data = nullptr;
};

// A new numpy array of the given shape that owns its (uninitialised) memory; fill it before
// returning it to Python. Allocate with the GIL held.
template <class T>
OutputArray<T> new_output(std::initializer_list<size_t> shape) {
  size_t count = 1;
  for (size_t extent : shape) count *= extent;
  T* data = new T[count == 0 ? 1 : count];
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<T*>(p); });
  return OutputArray<T>(data, shape, owner);
}

extern template class ContiguousInput<float>;
extern template class ContiguousInput<double>;

} // namespace waveiso::python
