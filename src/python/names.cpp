#include "names.h"

#include <cctype>
#include <string>

#include "errors.h"

namespace waveiso::python {

namespace {

bool equal_ignoring_case(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != b[i]) return false;
  return true;
}

template <class E, size_t K>
E parse_name(const std::array<std::pair<std::string_view, E>, K>& table, std::string_view what,
             std::string_view name) {
  for (const auto& [canonical, value] : table)
    if (equal_ignoring_case(name, canonical)) return value;
  std::string valid;
  for (const auto& [canonical, value] : table)
    valid += concat(valid.empty() ? "" : ", ", "'", canonical, "'");
  throw_value_error(what, ": expected one of ", valid, ", got '", name, "'");
}

} // namespace

Composition parse_composition(std::string_view name) {
  return parse_name(kCompositions, "composition", name);
}

RootFinder parse_root_finder(std::string_view name) {
  return parse_name(kRootFinders, "rootfinder", name);
}

void require_degree(int degree) {
  if (degree < kMinDegree || degree > kMaxDegree)
    throw_value_error("degree: expected 1, 2 or 3, got ", degree);
}

} // namespace waveiso::python
