#include "fusegraph/eval/trial.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <stdexcept>

#include "fusegraph/io/csv.hpp"
#include "fusegraph/math/rotation.hpp"

namespace fusegraph::eval {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

/// Prefixes p such that every `p<suffix>` is in the header.
std::vector<std::string> groups(const CsvReader& in, const std::vector<std::string>& suffixes) {
  std::vector<std::string> found;
  for (const std::string& name : in.header()) {
    if (!name.ends_with(suffixes[0])) continue;
    const std::string prefix = name.substr(0, name.size() - suffixes[0].size());
    bool all = true;
    for (const std::string& s : suffixes) all = all && in.find_column(prefix + s) >= 0;
    if (all) found.push_back(prefix);
  }
  return found;
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

/// The column for a scalar output: `name` itself or `<port>.name`; "" when none; throws on several.
std::string find_scalar(const CsvReader& in, const std::string& name, const std::string& what) {
  std::vector<std::string> found;
  for (const std::string& h : in.header()) {
    if (h == name || h.ends_with("." + name)) found.push_back(h);
  }
  if (found.size() > 1) {
    throw std::runtime_error(in.path() + ": several " + what + " columns (" + join(found) +
                             "): choose one");
  }
  return found.empty() ? "" : found.front();
}

}  // namespace

std::string recording_name(const std::string& recording) {
  std::string name = std::filesystem::path(recording).filename().string();
  for (const char* ext : {".csv.gz", ".csv"}) {
    if (name.ends_with(ext)) return name.substr(0, name.size() - std::string(ext).size());
  }
  return name;
}

std::string truth_path_for(const std::string& recording) {
  {
    CsvReader in(recording);
    if (in.find_column("qw") >= 0) return recording;
  }
  const std::filesystem::path p(recording);
  const std::filesystem::path truth = p.parent_path() / (recording_name(recording) + "_truth.csv");
  if (!std::filesystem::exists(truth)) {
    throw std::runtime_error(recording + ": no ground truth: neither qw columns nor " +
                             truth.string());
  }
  return truth.string();
}

TrialResult evaluate_trial(const std::string& estimate_csv, const std::string& truth_csv,
                           const EvaluationOptions& options) {
  TrialResult r;
  r.name = recording_name(truth_csv);
  if (r.name.ends_with("_truth")) r.name.resize(r.name.size() - 6);
  r.estimate_path = estimate_csv;
  r.truth_path = truth_csv;
  r.nis = NisStatistics(options.nis_dof, options.confidence);

  CsvReader est(estimate_csv, {.allow_empty = true});
  CsvReader truth(truth_csv, {.allow_empty = true});

  // Estimate columns: t, 4 (quaternion) or 3 (Euler) orientation columns, QRI, NIS.
  std::vector<int> est_cols{est.column("t")};
  bool euler = false;
  std::string q = options.columns.quaternion;
  if (q.empty() && options.columns.euler.empty()) {
    const auto found = groups(est, {".w", ".x", ".y", ".z"});
    if (found.size() > 1) {
      throw std::runtime_error(estimate_csv + ": several quaternion outputs (" + join(found) +
                               "): choose one (--quaternion)");
    }
    if (!found.empty()) q = found.front();
  }
  if (!q.empty()) {
    for (const char* c : {".w", ".x", ".y", ".z"}) est_cols.push_back(est.column(q + c));
    r.orientation_columns = q + ".{w,x,y,z}";
  } else {
    std::string e = options.columns.euler;
    if (e.empty()) {
      const auto found = groups(est, {".roll", ".pitch", ".yaw"});
      if (found.size() != 1) {
        throw std::runtime_error(estimate_csv + ": " +
                                 (found.empty() ? "no quaternion or Euler output"
                                                : "several Euler outputs (" + join(found) + ")") +
                                 ": choose one (--quaternion or --euler)");
      }
      e = found.front();
    }
    for (const char* c : {".roll", ".pitch", ".yaw"}) est_cols.push_back(est.column(e + c));
    r.orientation_columns = e + ".{roll,pitch,yaw}";
    euler = true;
  }
  r.qri_column = options.columns.qri == "-" ? ""
                 : options.columns.qri.empty()
                     ? find_scalar(est, "qri", "QRI")
                     : est.header()[static_cast<std::size_t>(est.column(options.columns.qri))];
  r.nis_column = options.columns.nis == "-" ? ""
                 : options.columns.nis.empty()
                     ? find_scalar(est, "nis", "NIS")
                     : est.header()[static_cast<std::size_t>(est.column(options.columns.nis))];
  if (!r.nis_column.empty()) {
    r.nis_gate_column =
        options.columns.nis_gate == "-" ? ""
        : options.columns.nis_gate.empty()
            ? find_scalar(est, "gamma_theta", "NIS gate")
            : est.header()[static_cast<std::size_t>(est.column(options.columns.nis_gate))];
  }
  const int qri_at = r.qri_column.empty() ? -1 : static_cast<int>(est_cols.size());
  if (qri_at >= 0) est_cols.push_back(est.column(r.qri_column));
  const int nis_at = r.nis_column.empty() ? -1 : static_cast<int>(est_cols.size());
  if (nis_at >= 0) est_cols.push_back(est.column(r.nis_column));
  const int gate_at = r.nis_gate_column.empty() ? -1 : static_cast<int>(est_cols.size());
  if (gate_at >= 0) est_cols.push_back(est.column(r.nis_gate_column));
  est.select(est_cols);

  std::vector<int> truth_cols{truth.column("t"), truth.column("qw"), truth.column("qx"),
                              truth.column("qy"), truth.column("qz")};
  const int movement = truth.find_column("movement");
  const int label = truth.find_column("quasi_static");
  if (movement >= 0) truth_cols.push_back(movement);
  if (label >= 0) truth_cols.push_back(label);
  truth.select(truth_cols);
  const int label_at = label >= 0 ? static_cast<int>(truth_cols.size()) - 1 : -1;
  r.has_labels = label >= 0 && qri_at >= 0;

  bool truth_row = truth.next();
  while (est.next()) {
    ++r.estimate_rows;
    const double t = est.value(0);
    while (truth_row && truth.value(0) < t - options.time_tolerance) truth_row = truth.next();
    if (!truth_row || std::abs(truth.value(0) - t) > options.time_tolerance) {
      ++r.unmatched_rows;
      continue;
    }
    // QRI and NIS: every paired sample where they are valid (not only movement samples).
    if (r.has_labels && std::isfinite(est.value(qri_at)) && std::isfinite(truth.value(label_at))) {
      r.qri.add(est.value(qri_at) > 0.5, truth.value(label_at) > 0.5);
    }
    if (nis_at >= 0 && std::isfinite(est.value(nis_at)) &&
        (gate_at < 0 || est.value(gate_at) == 1.0)) {
      r.nis.add(est.value(nis_at));
    }

    const Eigen::Quaterniond q_true(truth.value(1), truth.value(2), truth.value(3), truth.value(4));
    const bool counted = (movement < 0 || truth.value(5) == 1.0) && q_true.coeffs().allFinite() &&
                         q_true.norm() > 0.5;
    if (!counted) continue;
    ++r.counted;
    Eigen::Quaterniond q_est;
    if (euler) {
      const Eigen::Vector3d e(est.value(1), est.value(2), est.value(3));
      if (!e.allFinite()) {
        ++r.missing_estimate;
        continue;
      }
      q_est = rotation::euler_to_quaternion<double>(e);
    } else {
      q_est = Eigen::Quaterniond(est.value(1), est.value(2), est.value(3), est.value(4));
      if (!q_est.coeffs().allFinite() || q_est.norm() < 0.5) {
        ++r.missing_estimate;
        continue;
      }
    }
    r.errors.add(q_est, q_true);
  }
  return r;
}

namespace {}  // namespace

const std::vector<Metric>& metrics() {
  static const std::vector<Metric> c = {
      {"incl RMSE", [](const TrialResult& r) { return kDeg * r.errors.inclination.rms(); }},
      {"head RMSE", [](const TrialResult& r) { return kDeg * r.errors.heading.rms(); }},
      {"total RMSE", [](const TrialResult& r) { return kDeg * r.errors.total.rms(); }},
      {"roll RMSE", [](const TrialResult& r) { return kDeg * r.errors.roll.rms(); }},
      {"roll max", [](const TrialResult& r) { return kDeg * r.errors.roll.max_abs(); }},
      {"pitch RMSE", [](const TrialResult& r) { return kDeg * r.errors.pitch.rms(); }},
      {"pitch max", [](const TrialResult& r) { return kDeg * r.errors.pitch.max_abs(); }},
      {"yaw RMSE", [](const TrialResult& r) { return kDeg * r.errors.yaw.rms(); }},
      {"yaw max", [](const TrialResult& r) { return kDeg * r.errors.yaw.max_abs(); }},
      {"QRI prec", [](const TrialResult& r) { return r.qri.precision(); }},
      {"QRI recall", [](const TrialResult& r) { return r.qri.recall(); }},
      {"QRI F1", [](const TrialResult& r) { return r.qri.f1(); }},
      {"mean NIS", [](const TrialResult& r) { return r.nis.mean(); }},
      {"NIS in 95%", [](const TrialResult& r) { return r.nis.fraction_inside(); }},
  };
  return c;
}

namespace {

std::string number(double v, const char* format = "%.3f", const char* missing = "–") {
  if (!std::isfinite(v)) return missing;
  char text[64];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

/// Mean over the trials that have a finite value.
double mean_of(const std::vector<TrialResult>& trials, double (*value)(const TrialResult&)) {
  double sum = 0.0;
  int n = 0;
  for (const TrialResult& t : trials) {
    const double v = value(t);
    if (std::isfinite(v)) {
      sum += v;
      ++n;
    }
  }
  return n > 0 ? sum / n : std::nan("");
}

}  // namespace

std::string format_results(const std::vector<TrialResult>& trials) {
  std::string out = "| trial | samples |";
  std::string rule = "|---|---:|";
  for (const Metric& c : metrics()) {
    out += std::string(" ") + c.title + " |";
    rule += "---:|";
  }
  out += "\n" + rule + "\n";
  for (const TrialResult& t : trials) {
    out += "| " + t.name + " | " + std::to_string(t.counted - t.missing_estimate) + " |";
    for (const Metric& c : metrics()) out += " " + number(c.value(t)) + " |";
    out += "\n";
  }
  if (trials.size() > 1) {
    out += "| **mean** (" + std::to_string(trials.size()) + " trials) | |";
    for (const Metric& c : metrics()) out += " " + number(mean_of(trials, c.value)) + " |";
    out += "\n";
  }
  return out;
}

std::string format_results_csv(const std::vector<TrialResult>& trials) {
  std::string out = "trial,samples,missing_estimate,unmatched_rows";
  for (const Metric& c : metrics()) out += std::string(",") + c.title;
  out += "\n";
  for (const TrialResult& t : trials) {
    out += t.name + "," + std::to_string(t.counted - t.missing_estimate) + "," +
           std::to_string(t.missing_estimate) + "," + std::to_string(t.unmatched_rows);
    for (const Metric& c : metrics()) out += "," + number(c.value(t), "%.9g", "");
    out += "\n";
  }
  out += "mean,,,";
  for (const Metric& c : metrics()) out += "," + number(mean_of(trials, c.value), "%.9g", "");
  out += "\n";
  return out;
}

/// The recordings named by files and folders (a folder: its *.csv and *.csv.gz except truth and
/// estimate files), sorted per folder.
std::vector<std::string> find_recordings(const std::vector<std::string>& data) {
  std::vector<std::string> out;
  auto is_recording = [](const std::filesystem::path& p) {
    const std::string n = p.filename().string();
    return (n.ends_with(".csv") || n.ends_with(".csv.gz")) && !n.ends_with("_truth.csv") &&
           n.find("__") == std::string::npos;
  };
  for (const std::string& d : data) {
    if (std::filesystem::is_directory(d)) {
      std::vector<std::string> found;
      for (const auto& e : std::filesystem::directory_iterator(d)) {
        if (e.is_regular_file() && is_recording(e.path())) found.push_back(e.path().string());
      }
      std::sort(found.begin(), found.end());
      out.insert(out.end(), found.begin(), found.end());
    } else if (std::filesystem::exists(d)) {
      out.push_back(d);
    } else {
      throw std::runtime_error(d + ": no such file or folder");
    }
  }
  if (out.empty()) throw std::runtime_error("--data: no recordings (*.csv, *.csv.gz) found");
  return out;
}

/// Names of the nodes of `type` in the config, in file order.
std::vector<std::string> nodes_of_type(const ConfigPtr& root, const std::string& type) {
  std::vector<std::string> names;
  const ConfigPtr nodes = root->get("nodes");
  if (!nodes || nodes->kind != ConfigNode::Kind::kMap) return names;
  for (const auto& [name, spec] : nodes->map) {
    const ConfigPtr t = spec ? spec->get("type") : nullptr;
    if (t && t->kind == ConfigNode::Kind::kScalar && t->scalar == type) names.push_back(name);
  }
  return names;
}

}  // namespace fusegraph::eval
