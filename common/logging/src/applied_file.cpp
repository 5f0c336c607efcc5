#include "lunar/common/applied_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace lunar {

std::string write_applied(const std::string& out_dir, const std::string& service,
                          const std::map<std::string, double>& values) {
  if (out_dir.empty()) {
    return "";
  }
  const std::filesystem::path dir = std::filesystem::path(out_dir) / "applied";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    return dir.string() + ": " + ec.message();
  }
  const std::filesystem::path file = dir / (service + ".json");
  const std::filesystem::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << "{\"service\": \"" << service << "\", \"values\": {";
    bool first = true;
    char num[40];
    for (const auto& [k, x] : values) {
      // keys are YAML paths ([a-z0-9_.]): nothing to escape; a value that is not finite is null
      if (std::isfinite(x)) {
        std::snprintf(num, sizeof num, "%.17g", x);
      } else {
        std::snprintf(num, sizeof num, "null");
      }
      out << (first ? "\n  \"" : ",\n  \"") << k << "\": " << num;
      first = false;
    }
    out << "\n}}\n";
    out.flush();
    if (!out) {
      return tmp.string() + ": cannot write: " + std::strerror(errno);
    }
  }
  std::filesystem::rename(tmp, file, ec);
  return ec ? file.string() + ": " + ec.message() : "";
}

}  // namespace lunar
