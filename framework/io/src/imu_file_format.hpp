// Private to the IMU calibration and noise files (imu_calibration.cc, imu_noise.cc): the
// format/version header check and YAML scalars that read back exactly.
#pragma once

#include <charconv>
#include <cstdio>
#include <string>

#include "fusegraph/params.hpp"

namespace fusegraph::detail {

/// Requires `format: <format>` and `version: <version>` at the top of the file.
inline void check_format(const Params& root, const char* format, long version) {
  const std::string f = root.required_text("format", "file format name");
  if (f != format) {
    root.fail("format", "expected '" + std::string(format) + "', got '" + f + "'");
  }
  const long v = root.required_integer("version", "file format version");
  if (v != version) {
    root.fail("version", "unsupported version " + std::to_string(v) + " (this build reads " +
                             std::to_string(version) + ")");
  }
}

/// `s` as a YAML double-quoted string, with escapes for quotes, backslashes and control bytes.
inline std::string yaml_quote(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned char>(c));
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

/// `v` in the shortest form that reads back to the same double ("1e-05", "0.1").
inline std::string yaml_number(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

}  // namespace fusegraph::detail
