// The recorder's exact encodings (recorder.cpp): doubles as raw little-endian IEEE-754 bytes, JSON
// text with a clear error for invalid UTF-8, the NaN test and the UTC time stamp.
#pragma once

#include <Eigen/Core>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace rotoropt::recorder::encoding {

inline std::string encode(const double* d, Eigen::Index n) {
  std::string out(static_cast<size_t>(n) * 8, '\0');
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto u = std::bit_cast<std::uint64_t>(d[i]);
    for (int b = 0; b < 8; ++b)
      out[static_cast<size_t>(i) * 8 + b] = static_cast<char>((u >> (8 * b)) & 0xFF);
  }
  return out;
}

inline void decode(const unsigned char* bytes, Eigen::Index n, double* d) {
  for (Eigen::Index i = 0; i < n; ++i) {
    std::uint64_t u = 0;
    for (int b = 0; b < 8; ++b) u |= std::uint64_t(bytes[i * 8 + b]) << (8 * b);
    d[i] = std::bit_cast<double>(u);
  }
}

inline std::string json_text(const nlohmann::json& j) {
  try {
    return j.dump();
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(std::string("recorder: a string is not valid UTF-8: ") + e.what());
  }
}

template <class Derived>
bool has_nan(const Eigen::DenseBase<Derived>& m) {
  for (Eigen::Index j = 0; j < m.cols(); ++j)
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      if (std::isnan(m(i, j))) return true;
  return false;
}

inline std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace rotoropt::recorder::encoding
