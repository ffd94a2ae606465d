// Run-time choices of the Python API and their one-time dispatch into template instantiations.
//
// Names are what Python passes ("sb2", "lr81", degree 3, dtype float32); the with_* helpers turn
// each into a compile-time constant once, outside every loop (DESIGN §3, STYLE B4.3), so the
// loops themselves never branch on a run-time choice.
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "../core/dispatch.h"
#include "array_args.h"
#include "waveiso/poly/compose.h"
#include "waveiso/roots/first_root.h"

namespace waveiso::python {

// Canonical names, in the order of the paper's Tables 1 and 2.
inline constexpr std::array<std::pair<std::string_view, Composition>, 5> kCompositions{{
    {"naive", Composition::kNaive},
    {"pf", Composition::kPF},
    {"sb0", Composition::kSB0},
    {"sb1", Composition::kSB1},
    {"sb2", Composition::kSB2},
}};
inline constexpr std::array<std::pair<std::string_view, RootFinder>, 4> kRootFinders{{
    {"lr81", RootFinder::kLR81},
    {"mr07", RootFinder::kMR07},
    {"rf", RootFinder::kRegulaFalsi},
    {"sturm", RootFinder::kSturm},
}};
enum class Backend { kCpu, kCuda };
inline constexpr std::array<std::pair<std::string_view, Backend>, 2> kBackends{{
    {"cpu", Backend::kCpu},
    {"cuda", Backend::kCuda},
}};

// Case-insensitive comparison with a lower-case canonical name.
bool equal_ignoring_case(std::string_view name, std::string_view canonical);
// "'a', 'b', 'c'"
std::string quoted_list(const std::string_view* names, size_t count);
[[noreturn]] void throw_unknown_name(std::string_view what, const std::string& valid,
                                     std::string_view name);

// The value that `name` stands for in `table` (case-insensitive); ValueError naming `what`, the
// valid names and the one found otherwise.
template <class E, size_t K>
E parse_name(const std::array<std::pair<std::string_view, E>, K>& table, std::string_view what,
             std::string_view name) {
  for (const auto& [canonical, value] : table)
    if (equal_ignoring_case(name, canonical)) return value;
  std::array<std::string_view, K> names;
  for (size_t i = 0; i < K; ++i) names[i] = table[i].first;
  throw_unknown_name(what, quoted_list(names.data(), K), name);
}

// The canonical name of `value` in `table`.
template <class E, size_t K>
std::string_view name_of(const std::array<std::pair<std::string_view, E>, K>& table, E value) {
  for (const auto& [canonical, v] : table)
    if (v == value) return canonical;
  return "unknown";
}

// Case-insensitive ("SB2" as in the paper works too); ValueError listing the valid names.
Composition parse_composition(std::string_view name);
RootFinder parse_root_finder(std::string_view name);

// ValueError unless 1 <= degree <= 3.
void require_degree(int degree);

// with_degree (src/core/dispatch.h), with the bindings' ValueError for a degree outside 1..3.
template <class F>
decltype(auto) with_degree(int degree, F&& f) {
  require_degree(degree);
  return waveiso::with_degree(degree, std::forward<F>(f));
}

template <class F>
decltype(auto) with_scalar(ScalarType t, F&& f) {
  if (t == ScalarType::kFloat32) return f(std::type_identity<float>{});
  return f(std::type_identity<double>{});
}

} // namespace waveiso::python
