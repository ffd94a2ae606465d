#include "names.h"

#include <cctype>
#include <string>

#include "errors.h"

namespace waveiso::python {

bool equal_ignoring_case(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != b[i]) return false;
  return true;
}

std::string quoted_list(const std::string_view* names, size_t count) {
  std::string valid;
  for (size_t i = 0; i < count; ++i) valid += concat(i ? ", " : "", "'", names[i], "'");
  return valid;
}

[[noreturn]] void throw_unknown_name(std::string_view what, const std::string& valid,
                                     std::string_view name) {
  throw_value_error(what, ": expected one of ", valid, ", got '", name, "'");
}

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
