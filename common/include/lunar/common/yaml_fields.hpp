#pragma once
/// Field-by-field reading of YAML configuration files (scenarios, flight configurations): every
/// value type- and range-checked, every unknown key rejected, and every error one line
/// "FILE: FIELD = VALUE: BOUND" (a ConfigError). Host code only (yaml-cpp throws).

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "lunar/common/errors.hpp"

namespace lunar::yaml {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline std::string fmt_number(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

/// Text for a one-line message: line breaks and other control characters as escapes (\n, \xNN).
inline std::string one_line(const std::string& s) {
  std::string out;
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '\n') {
      out += "\\n";
    } else if (ch == '\r') {
      out += "\\r";
    } else if (u < 0x20 || u == 0x7f) {
      static const char* const kHex = "0123456789abcdef";
      out += "\\x";
      out += kHex[u >> 4U];
      out += kHex[u & 0xfU];
    } else {
      out += ch;
    }
  }
  return out;
}

/// The whole text of a configuration file for its parser; a ConfigError "PATH: cannot open the
/// WHAT" when it does not open, or names a folder (which opens, and reads empty).
inline std::string read_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw ConfigError(path + ": cannot open the " + what + ": it is a folder");
  }
  std::ifstream in(path);
  if (!in) {
    throw ConfigError(path + ": cannot open the " + what);
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Reads one YAML mapping, checking every field's type and range, and rejecting unknown keys.
class Section {
 public:
  Section(const YAML::Node& node, std::string file, std::string path)
      : node_(node), file_(std::move(file)), path_(std::move(path)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) {
      fail(path_.empty() ? "(top level)" : path_, "<not a mapping>", "must be a mapping of fields");
    }
    // A key yaml-cpp cannot compare with a field's name (a list, a mapping, null) would throw
    // from every look-up: it is the file's error, named by its line.
    if (node_ && node_.IsMap()) {
      for (const auto& kv : node_) {
        if (!kv.first.IsScalar()) {
          fail(field("<key at line " + std::to_string(kv.first.Mark().line + 1) + ">"),
               kv.first.IsSequence() ? "<a list>" : (kv.first.IsMap() ? "<a mapping>" : "<null>"),
               "a field's name must be a scalar");
        }
      }
    }
  }

  [[noreturn]] void fail(const std::string& field, const std::string& value, const std::string& bound) const {
    throw ConfigError(file_ + ": " + one_line(field) + " = " + one_line(value) + ": " + one_line(bound));
  }

  std::string field(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  /// Number in [lo, hi] (lo_open/hi_open for strict bounds); keeps def when absent.
  double number(const std::string& key, double def, double lo, double hi, bool lo_open = false, bool hi_open = false) {
    const YAML::Node n = get(key);
    if (!n) {
      return def;
    }
    double v = 0.0;
    const std::string text = n.IsScalar() ? n.Scalar() : std::string("<not a number>");
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(field(key), text, "must be a number");
    }
    if (!std::isfinite(v)) {
      fail(field(key), text, "must be a finite number");
    }
    const bool below = lo_open ? v <= lo : v < lo;
    const bool above = hi_open ? v >= hi : v > hi;
    if (below || above) {
      fail(field(key), fmt_number(v), bound_text(lo, hi, lo_open, hi_open));
    }
    return v;
  }

  std::optional<double> optional_number(const std::string& key, double lo, double hi, bool lo_open = false) {
    if (!get(key)) {
      return std::nullopt;
    }
    return number(key, 0.0, lo, hi, lo_open);
  }

  std::uint64_t uinteger(const std::string& key, std::uint64_t def) {
    const YAML::Node n = get(key);
    if (!n) {
      return def;
    }
    try {
      const auto v = n.as<long long>();
      if (v < 0) {
        fail(field(key), n.Scalar(), "must be an integer >= 0");
      }
      return static_cast<std::uint64_t>(v);
    } catch (const YAML::Exception&) {
      fail(field(key), n.IsScalar() ? n.Scalar() : "<not a scalar>", "must be an integer >= 0");
    }
  }

  bool boolean(const std::string& key, bool def) {
    const YAML::Node n = get(key);
    if (!n) {
      return def;
    }
    try {
      return n.as<bool>();
    } catch (const YAML::Exception&) {
      fail(field(key), n.IsScalar() ? n.Scalar() : "<not a scalar>", "must be true or false");
    }
  }

  std::string text(const std::string& key, const std::string& def, const std::set<std::string>& allowed = {}) {
    const YAML::Node n = get(key);
    if (!n) {
      return def;
    }
    if (!n.IsScalar()) {
      fail(field(key), "<not a scalar>", "must be a string");
    }
    const std::string& v = n.Scalar();
    if (!allowed.empty() && allowed.count(v) == 0) {
      std::string list;
      for (const auto& a : allowed) {
        list += (list.empty() ? "" : ", ") + a;
      }
      fail(field(key), v, "must be one of " + list);
    }
    return v;
  }

  /// Period in ns from a rate in Hz; the period must be a whole number of nanoseconds.
  std::int64_t period_from_hz(const std::string& key, std::int64_t def_ns, double max_hz) {
    const double def_hz = 1e9 / static_cast<double>(def_ns);
    const double hz = number(key, def_hz, 0.0, max_hz, true);
    const double period = 1e9 / hz;
    const auto period_ns = static_cast<std::int64_t>(std::llround(period));
    if (std::fabs(period - static_cast<double>(period_ns)) > 1e-6 * period) {
      fail(field(key), fmt_number(hz), "must give a whole number of nanoseconds per period");
    }
    return period_ns;
  }

  Section sub(const std::string& key) { return Section(get(key), file_, field(key)); }

  /// Marks a key read elsewhere (a list), so finish() accepts it.
  void mark(const std::string& key) { used_.insert(key); }

  /// Rejects every key that was never read: a typo never passes silently.
  void finish() const {
    if (!node_ || !node_.IsMap()) {
      return;
    }
    for (const auto& kv : node_) {
      const std::string key = kv.first.as<std::string>();
      if (used_.count(key) == 0) {
        fail(field(key), kv.second.IsScalar() ? kv.second.Scalar() : "...", "unknown field");
      }
    }
  }

 private:
  YAML::Node get(const std::string& key) {
    used_.insert(key);
    if (!node_ || !node_.IsMap()) {
      return YAML::Node(YAML::NodeType::Undefined);
    }
    YAML::Node n = node_[key];
    if (n && n.IsNull()) {
      fail(field(key), "null", "must have a value");
    }
    return n;
  }

  static std::string bound_text(double lo, double hi, bool lo_open, bool hi_open) {
    if (hi == kInf) {
      return std::string("must be ") + (lo_open ? "> " : ">= ") + fmt_number(lo);
    }
    return std::string("must be in ") + (lo_open ? "(" : "[") + fmt_number(lo) + ", " + fmt_number(hi) +
           (hi_open ? ")" : "]");
  }

  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string> used_;
};

inline void check_multiple(const Section& s, const std::string& field, std::int64_t period_ns, std::int64_t base_ns,
                           const std::string& base_name) {
  if (period_ns % base_ns != 0) {
    s.fail(field, std::to_string(1e9 / static_cast<double>(period_ns)) + " Hz",
           "period must be a whole multiple of the " + base_name + " (" + std::to_string(base_ns) + " ns)");
  }
}

/// Runs a parser, any yaml-cpp exception it lets out (a conversion the checks above do not guard)
/// becoming the file's ConfigError with its line: bad input never ends as a crash or exit 3. Its
/// ConfigErrors are made one line (a file's text quoted in one may hold a line break).
template <class F>
auto guarded(const std::string& file, F&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (const ConfigError& e) {
    throw ConfigError(one_line(e.what()));  // a value or a path quoted in it stays on its line
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ": line " + std::to_string(e.mark.line + 1) + ", column " +
                      std::to_string(e.mark.column + 1) + ": " + one_line(e.msg));
  }
}

/// A name that may become a folder's (an output folder, a job's): letters, digits, '_', '.', '-',
/// starting with a letter or digit (so never "..", never a path), at most max_len characters.
inline bool valid_name(const std::string& s, std::size_t max_len) {
  const auto alnum = [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9');
  };
  if (s.empty() || s.size() > max_len || !alnum(s.front())) {
    return false;
  }
  for (const char ch : s) {
    if (!alnum(ch) && ch != '_' && ch != '.' && ch != '-') {
      return false;
    }
  }
  return true;
}

/// Parses YAML text; a syntax error becomes one line with the file and line number.
inline YAML::Node load_text(const std::string& yaml_text, const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file + ": line " + std::to_string(e.mark.line + 1) + ": invalid YAML: " + one_line(e.msg));
  }
  if (!root || root.IsNull()) {
    throw ConfigError(file + ": (top level) = <empty>: must be a mapping of fields");
  }
  return root;
}

}  // namespace lunar::yaml
