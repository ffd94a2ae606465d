// Output of the benchmarks: Markdown tables on stdout (pasted into BENCHMARKS.md as they are) and
// a JSON record with the measurements and their context (STYLE B8: CPU, compiler, flags).
#pragma once

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#ifndef WAVEISO_BENCH_CXX_FLAGS
#define WAVEISO_BENCH_CXX_FLAGS "unknown"
#endif

namespace waveiso::bench {

// ---- JSON ---------------------------------------------------------------------------------------

// Just enough JSON: null, bool, number, string, array, object (keys in insertion order).
class Json {
public:
  Json() = default;
  template <class A>
  requires std::is_arithmetic_v<A>
  Json(A v) { // implicit, so that values read naturally in set() and push()
    if constexpr (std::is_same_v<A, bool>) {
      m_kind = Kind::kBool;
      m_bool = v;
    } else {
      m_kind = Kind::kNumber;
      m_number = static_cast<double>(v);
    }
  }
  Json(std::string s) : m_kind(Kind::kString), m_string(std::move(s)) {}
  Json(const char* s) : Json(std::string(s)) {}

  static Json array() { return Json(Kind::kArray); }
  static Json object() { return Json(Kind::kObject); }

  Json& push(Json v) {
    m_items.push_back(std::move(v));
    return *this;
  }
  Json& set(std::string key, Json v) {
    m_keys.push_back(std::move(key));
    m_items.push_back(std::move(v));
    return *this;
  }

  void dump(std::ostream& os, int indent = 0) const {
    const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
    switch (m_kind) {
    case Kind::kNull: os << "null"; break;
    case Kind::kBool: os << (m_bool ? "true" : "false"); break;
    case Kind::kNumber:
      if (std::isfinite(m_number)) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.9g", m_number);
        os << buf;
      } else {
        os << "null"; // JSON has no inf or NaN
      }
      break;
    case Kind::kString: write_string(os, m_string); break;
    case Kind::kArray:
    case Kind::kObject: {
      const bool obj = m_kind == Kind::kObject;
      os << (obj ? '{' : '[');
      for (std::size_t i = 0; i < m_items.size(); ++i) {
        os << (i ? ",\n" : "\n") << pad;
        if (obj) {
          write_string(os, m_keys[i]);
          os << ": ";
        }
        m_items[i].dump(os, indent + 2);
      }
      if (!m_items.empty()) os << '\n' << std::string(static_cast<std::size_t>(indent), ' ');
      os << (obj ? '}' : ']');
      break;
    }
    }
  }

private:
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };
  explicit Json(Kind k) : m_kind(k) {}

  static void write_string(std::ostream& os, const std::string& s) {
    os << '"';
    for (const char c : s) {
      if (c == '"' || c == '\\') os << '\\' << c;
      else if (c == '\n') os << "\\n";
      else os << c;
    }
    os << '"';
  }

  Kind m_kind = Kind::kNull;
  bool m_bool = false;
  double m_number = 0.0;
  std::string m_string;
  std::vector<Json> m_items;
  std::vector<std::string> m_keys; // objects only, parallel to m_items
};

inline void write_json(const std::string& path, const Json& j) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  std::ofstream out(p);
  j.dump(out);
  out << '\n';
  std::cout << "\nwrote " << path << '\n';
}

// ---- context ------------------------------------------------------------------------------------

inline std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  return "unknown";
}

// The 1-, 5- and 15-minute load averages: on a shared machine, how much the timings were disturbed.
inline std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  if (!(in >> one >> five >> fifteen)) return "unknown";
  return one + " " + five + " " + fifteen;
}

inline std::string compiler_name() {
#if defined(__clang__)
  return std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("gcc ") + __VERSION__;
#else
  return "unknown";
#endif
}

inline bool is_optimised_build() {
#if defined(NDEBUG) && defined(__OPTIMIZE__)
  return true;
#else
  return false;
#endif
}

inline Json machine_json() {
  return Json::object()
      .set("cpu", cpu_model())
      .set("hardware_threads", static_cast<int>(std::thread::hardware_concurrency()))
      .set("threads_used", 1)
      .set("compiler", compiler_name())
      .set("flags", WAVEISO_BENCH_CXX_FLAGS)
      .set("optimised", is_optimised_build())
      .set("load_average_at_start", load_average());
}

inline void print_context(const std::string& title, const std::string& volume) {
  std::cout << "# " << title << "\n\n"
            << "cpu: " << cpu_model() << " (1 thread of " << std::thread::hardware_concurrency()
            << ")\ncompiler: " << compiler_name() << "\nflags: " << WAVEISO_BENCH_CXX_FLAGS
            << "\nload average: " << load_average() << "\nvolume: " << volume << '\n';
  if (!is_optimised_build())
    std::cout << "WARNING: not an optimised (Release) build: timings are meaningless\n";
}

// ---- tables -------------------------------------------------------------------------------------

struct Table {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  void print() const {
    std::cout << '\n' << title << "\n\n";
    print_row(header);
    std::vector<std::string> rule(header.size(), "---");
    print_row(rule);
    for (const auto& r : rows) print_row(r);
    std::cout << std::flush; // a run stopped later keeps the tables it printed
  }

private:
  static void print_row(const std::vector<std::string>& cells) {
    std::cout << '|';
    for (const auto& c : cells) std::cout << ' ' << c << " |";
    std::cout << '\n';
  }
};

// `digits` significant digits, e.g. fmt(0.0123456, 3) == "0.0123".
inline std::string fmt(double v, int digits = 3) {
  if (!std::isfinite(v)) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

inline std::string fmt_int(long long v) { return std::to_string(v); }

} // namespace waveiso::bench
