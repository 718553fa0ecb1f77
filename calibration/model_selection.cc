// Model selection of the optional misalignment terms of ALGORITHM §3.3/§3.4 [L: imu_tk] (issue 16
// item 4, README "Model selection") and the report's warnings about weakly determined gains (issue
// 16 item 2).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "calibration_internal.hpp"

namespace fusegraph::calib {
namespace {

// A number as %.*g.
std::string num(double v, int digits = 3) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*g", digits, v);
  return text;
}

}  // namespace

// Nested least-squares models (the simple one is the full one with the terms at 0): under the
// hypothesis that the terms are 0, and residuals independent with equal variance,
//   F = ((RSS₀ − RSS₁) / q) / (RSS₁ / (n − p₁)) ~ F(q, n − p₁),
// q the number of terms, n the independent residual components, p₁ the full model's parameters.
// The terms are kept when P(F > f) < alpha (0.01), and the full model determines all of them.
ModelDecision decide_terms(const std::string& terms, Choice mode, const FitStatistics& simple,
                           const FitStatistics* full, bool full_identified, const std::string& why,
                           double alpha) {
  ModelDecision d;
  d.terms = terms;
  d.mode = mode;
  if (mode != Choice::kAuto) {
    d.enabled = mode == Choice::kOn;
    d.reason = std::string(d.enabled ? "on" : "off") + " (set by the job)";
    return d;
  }
  if (full == nullptr || !full_identified) {
    d.reason =
        "off (auto: the poses do not identify the terms" + (why.empty() ? "" : ": " + why) + ")";
    return d;
  }
  d.df1 = full->parameters - simple.parameters;
  d.df2 = full->equations - full->parameters;
  if (!(d.df1 > 0.0) || !(d.df2 > 0.0)) {
    d.reason = "off (auto: " + num(full->equations) + " equations are too few for " +
               num(full->parameters) + " parameters)";
    return d;
  }
  const double drop = std::max(0.0, simple.rss - full->rss);
  d.f = full->rss > 0.0 ? (drop / d.df1) / (full->rss / d.df2)
                        : (drop > 0.0 ? std::numeric_limits<double>::infinity() : 0.0);
  d.p_value = f_distribution_survival(d.f, d.df1, d.df2);
  d.f_critical = f_distribution_critical(alpha, d.df1, d.df2);
  d.enabled = d.p_value < alpha;
  d.reason = std::string(d.enabled ? "on" : "off") + " (auto: F = " + num(d.f) +
             (d.enabled ? " > " : " <= ") + "F(" + num(d.df1) + ", " + num(d.df2) + "; " +
             num(1.0 - alpha) + ") = " + num(d.f_critical) + ", p = " + num(d.p_value, 2) +
             "; residual sum of squares " + num(simple.rss, 4) + " without, " + num(full->rss, 4) +
             " with the terms)";
  return d;
}

void weak_gain_warnings(const char* sensor, const ImuSensorCalibration& s,
                        const FitStatistics& stats, double limit,
                        std::vector<std::string>& warnings) {
  static const char* kAxis[3] = {"x", "y", "z"};
  const bool gyro = std::string(sensor) == "gyroscope";
  for (std::size_t j = 0; j < s.channels.size() && j < stats.gain_rel_std.size(); ++j) {
    const double rel = stats.gain_rel_std[j];
    if (rel <= limit) continue;
    const ImuChannelCalibration& c = s.channels[j];
    const char* axis = kAxis[std::clamp(c.axis, 0, 2)];
    std::string w = std::string(sensor) + "." + c.name + ".gain (body " + axis + ") is ";
    if (std::isinf(rel)) {
      w += "not determined by the data (its standard deviation is written as 0, not known)";
    } else {
      w += "weakly determined: relative sigma " + num(100.0 * rel, 2) + " % (the limit is " +
           num(100.0 * limit, 2) + " %";
      if (gyro && stats.gain_condition > 0.0) {
        w += "; condition number of the gyro gains " + num(stats.gain_condition);
      }
      w += ")";
    }
    if (gyro) {
      w += std::string("; record a turn about ") + axis + " (a known 360 deg turn, `turns:`), " +
           "or more rotations about " + axis + " while " + axis +
           " is horizontal (a rotation about the vertical does not change gravity's direction)";
    } else {
      w += std::string("; record more poses with ") + axis + " near vertical (up and down)";
    }
    warnings.push_back(std::move(w));
  }
  if (!stats.scale_from_residuals && stats.parameters > 0.0) {
    warnings.push_back(std::string(sensor) + ": " + num(stats.equations) +
                       " independent equations for " + num(stats.parameters) +
                       " parameters cannot estimate the scale of the residuals; the standard "
                       "deviations are " +
                       (stats.noise_floor ? "the white noise measured at rest, propagated"
                                          : "from the a-priori sigma") +
                       ", blind to any other error (record more poses)");
  }
}

}  // namespace fusegraph::calib
