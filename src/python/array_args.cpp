#include "array_args.h"

#include <cmath>
#include <sstream>

#include <nanobind/stl/string.h>

#include "errors.h"

namespace waveiso::python {

bool is_c_contiguous(const InputArray& a) {
  int64_t expected = 1;
  for (size_t i = a.ndim(); i-- > 0;) {
    // The stride of an axis of extent 1 is never used to address anything.
    if (a.shape(i) != 1 && a.stride(i) != expected) return false;
    expected *= static_cast<int64_t>(a.shape(i));
  }
  return true;
}

namespace {

// Copy any strided float32/float64 array into C order, converting to T.
template <class Source, class T>
void copy_c_order(const InputArray& a, T* out) {
  const auto* base = static_cast<const Source*>(a.data());
  const size_t ndim = a.ndim();
  const size_t count = a.size();
  std::vector<size_t> index(ndim, 0);
  int64_t offset = 0;
  for (size_t n = 0; n < count; ++n) {
    out[n] = static_cast<T>(base[offset]);
    // Odometer increment of the multi-index, last axis fastest, updating the element offset.
    for (size_t i = ndim; i-- > 0;) {
      offset += a.stride(i);
      if (++index[i] < a.shape(i)) break;
      offset -= a.stride(i) * static_cast<int64_t>(a.shape(i));
      index[i] = 0;
    }
  }
}

} // namespace

std::string dtype_name(const InputArray& a) {
  const nb::dlpack::dtype d = a.dtype();
  using Code = nb::dlpack::dtype_code;
  std::string kind;
  switch (static_cast<Code>(d.code)) {
    case Code::Int: kind = "int"; break;
    case Code::UInt: kind = "uint"; break;
    case Code::Float: kind = "float"; break;
    case Code::Bfloat: kind = "bfloat"; break;
    case Code::Complex: kind = "complex"; break;
    case Code::Bool: return "bool";
    default: kind = concat("dlpack-code-", int(d.code), "-");
  }
  std::string name = concat(kind, int(d.bits));
  if (d.lanes != 1) name += concat("x", d.lanes);
  return name;
}

ScalarType float_type_of(const InputArray& a, std::string_view name) {
  if (a.dtype() == nb::dtype<float>()) return ScalarType::kFloat32;
  if (a.dtype() == nb::dtype<double>()) return ScalarType::kFloat64;
  throw_type_error(name, ": expected dtype float32 or float64, got ", dtype_name(a),
                   " (convert explicitly, e.g. with .astype(numpy.float32))");
}

ScalarType parse_dtype(nb::handle dtype) {
  std::string name;
  try {
    nb::object np_dtype = nb::module_::import_("numpy").attr("dtype")(dtype);
    name = nb::cast<std::string>(np_dtype.attr("name"));
  } catch (const nb::python_error&) {
    name = nb::cast<std::string>(nb::repr(dtype));
  }
  if (name == "float32") return ScalarType::kFloat32;
  if (name == "float64") return ScalarType::kFloat64;
  throw_type_error("dtype: expected float32 or float64, got ", name);
}

std::string shape_string(const InputArray& a) {
  std::ostringstream os;
  os << '(';
  for (size_t i = 0; i < a.ndim(); ++i) os << (i ? ", " : "") << a.shape(i);
  os << (a.ndim() == 1 ? ",)" : ")");
  return os.str();
}

void require_shape(const InputArray& a, std::string_view name,
                   std::initializer_list<int64_t> expected, std::string_view context) {
  bool ok = a.ndim() == expected.size();
  size_t i = 0;
  for (int64_t extent : expected) {
    if (ok && extent != kAnyExtent && a.shape(i) != static_cast<size_t>(extent)) ok = false;
    ++i;
  }
  if (ok) return;
  std::ostringstream want;
  want << '(';
  i = 0;
  for (int64_t extent : expected) {
    want << (i++ ? ", " : "");
    if (extent == kAnyExtent) want << 'n';
    else want << extent;
  }
  want << (expected.size() == 1 ? ",)" : ")");
  throw_value_error(name, ": expected shape ", want.str(), context.empty() ? "" : " ", context,
                    ", got ", shape_string(a));
}

template <class T>
void require_finite_rows(const T* data, size_t rows, size_t cols, std::string_view name) {
  for (size_t r = 0; r < rows; ++r) {
    const T* row = data + r * cols;
    bool finite = true;
    for (size_t c = 0; c < cols; ++c) finite = finite && std::isfinite(row[c]);
    if (finite) continue;
    std::string values;
    for (size_t c = 0; c < cols; ++c) values += concat(c ? ", " : "", row[c]);
    throw_value_error(name, ": expected finite values, got ", name, "[", r, "] = (", values, ")");
  }
}

void require_finite(double value, std::string_view name) {
  if (!std::isfinite(value)) throw_value_error(name, ": expected a finite number, got ", value);
}

template <class T>
ContiguousInput<T>::ContiguousInput(const InputArray& a) {
  if (a.dtype() == nb::dtype<T>() && is_c_contiguous(a)) {
    m_data = static_cast<const T*>(a.data());
    return;
  }
  m_copy.resize(a.size());
  if (float_type_of(a, "array") == ScalarType::kFloat32) copy_c_order<float>(a, m_copy.data());
  else copy_c_order<double>(a, m_copy.data());
  m_data = m_copy.data();
}

template class ContiguousInput<float>;
template class ContiguousInput<double>;
template void require_finite_rows(const float*, size_t, size_t, std::string_view);
template void require_finite_rows(const double*, size_t, size_t, std::string_view);

} // namespace waveiso::python
