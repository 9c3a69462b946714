#include "rotoropt/core/output.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace rotoropt {

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::filesystem::path target(path);
  const std::filesystem::path tmp =
      target.parent_path() / fmt::format(".{}.tmp.{}", target.filename().string(), ::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(fmt::format("{}: cannot write ({})", path, std::strerror(errno)));
    out << content;
    out.flush();
    if (!out) {
      std::filesystem::remove(tmp);
      throw std::runtime_error(fmt::format("{}: write failed", path));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error(fmt::format("{}: cannot rename temporary file ({})", path, ec.message()));
  }
}

std::string format_number(double x, int decimals, int width) {
  std::string s;
  const double a = std::abs(x);
  if (!std::isfinite(x)) {
    s = std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
  } else if (a == 0.0) {
    s = fmt::format("{:.{}f}", 0.0, decimals);
  } else if (a < std::pow(10.0, -decimals) || a >= 1e7) {
    s = fmt::format("{:.{}e}", x, decimals);
  } else {
    s = fmt::format("{:.{}f}", x, decimals);
  }
  return width > 0 ? fmt::format("{:>{}}", s, width) : s;
}

std::string format_fixed(double x, int decimals, int width) {
  if (!std::isfinite(x) || std::abs(x) >= 1e7) return format_number(x, decimals, width);
  const bool shows_as_zero = std::abs(x) < 0.5 * std::pow(10.0, -decimals);
  const std::string s = fmt::format("{:.{}f}", shows_as_zero ? 0.0 : x, decimals);
  return width > 0 ? fmt::format("{:>{}}", s, width) : s;
}

std::string format_frequency(double per_rev, int decimals, int width) {
  std::string s;
  if (std::isfinite(per_rev) && std::abs(per_rev) < kRigidPerRev)
    s = "rigid";
  else if (per_rev < 0)
    s = "divergent";
  else
    s = format_number(per_rev, decimals);
  return width > 0 ? fmt::format("{:>{}}", s, width) : s;
}

void require_finite(const nlohmann::ordered_json& j, const std::string& where) {
  if (j.is_number_float() && !std::isfinite(j.get<double>()))
    throw std::runtime_error(fmt::format("non-finite result at {}", where.empty() ? "/" : where));
  if (j.is_object())
    for (auto it = j.begin(); it != j.end(); ++it) require_finite(it.value(), where + "/" + it.key());
  if (j.is_array())
    for (std::size_t i = 0; i < j.size(); ++i) require_finite(j[i], fmt::format("{}/{}", where, i));
}

}  // namespace rotoropt
