// Error messages of the Python API (STYLE B6).
//
// Every check names the argument, the rule and the value found, e.g.
//   "cells: expected shape (n, 4, 4, 4) for degree 3, got (10, 3, 3, 3)".
// Bad values throw std::invalid_argument (nanobind raises ValueError), bad types throw
// nb::type_error (TypeError). Nothing here terminates the process.
#pragma once

#include <charconv>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include <nanobind/nanobind.h>

namespace waveiso::python {

namespace detail {
// Floating-point values in the shortest form that round-trips (std::to_chars), so the user sees
// exactly the value the check saw, as Python would print it: 1e-09, not 1.0000000000000001e-09.
template <class T>
void append(std::ostringstream& os, const T& value) {
  if constexpr (std::is_floating_point_v<T>) {
    char buffer[64];
    const auto end = std::to_chars(buffer, buffer + sizeof buffer, value).ptr;
    os.write(buffer, end - buffer);
  } else {
    os << value;
  }
}
} // namespace detail

template <class... Args>
std::string concat(const Args&... args) {
  std::ostringstream os;
  (detail::append(os, args), ...);
  return os.str();
}

template <class... Args>
[[noreturn]] void throw_value_error(const Args&... args) {
  throw std::invalid_argument(concat(args...));
}

template <class... Args>
[[noreturn]] void throw_type_error(const Args&... args) {
  throw nanobind::type_error(concat(args...).c_str());
}

} // namespace waveiso::python
