#include "fusegraph/io/table_source.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace fusegraph {
namespace {

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

TableColumns parse_output(const Params& o, const std::string& node, const std::string& name) {
  TableColumns c;
  c.name = name;
  const std::string type_name =
      o.required_text("type", "port type (scalar, vector3, euler, quaternion, imu, vector<n>)");
  c.columns = o.texts("columns", {}, "column names, one per component of the type");
  // `scale` is one number (scale: 2) or a list (scale: [1, 1, -1]).
  const char* scale_doc = "factor on the cells: one number, or one per column";
  std::vector<double> scale;
  try {
    scale = o.numbers("scale", {1.0}, scale_doc);
  } catch (const ConfigError&) {
    scale = {o.number("scale", 1.0, scale_doc)};
  }
  if (o.describing()) return c;
  c.type = types::by_name(type_name);
  if (c.type.dim <= 0 || c.type.is_any()) o.fail("type", "unknown port type '" + type_name + "'");
  const int dim = c.type.dim;
  if (static_cast<int>(c.columns.size()) != dim) {
    o.fail("columns", "type '" + c.type.name + "' has " + std::to_string(dim) + " components but " +
                          std::to_string(c.columns.size()) + " columns are given");
  }
  // A type without component names (vector<n>) is labelled with its columns, so that a consumer
  // can check what it is given (imu_model against its calibration's channel names) and a
  // csv_sink downstream writes the same names.
  if (c.type.components.empty() && dim > 1) c.type.components = c.columns;
  if (scale.size() != 1 && static_cast<int>(scale.size()) != dim) {
    o.fail("scale", (dim == 1 ? std::string("expected 1 number")
                              : "expected 1 or " + std::to_string(dim) + " numbers") +
                        ", got " + std::to_string(scale.size()));
  }
  c.scale = scale.size() == 1 ? Eigen::VectorXd::Constant(dim, scale[0])
                              : Eigen::Map<const Eigen::VectorXd>(scale.data(), dim).eval();
  c.columns_where = o.where("columns");
  c.columns_key = "nodes." + node + ".params.outputs." + name + ".columns";
  return c;
}

}  // namespace

TableSourceParams parse_table_source(const Params& p, const std::string& node,
                                     const char* rate_doc) {
  TableSourceParams t;
  t.time_column = p.text("time", "t", "name of the time column");
  t.time_where = p.where(p.has("time") ? "time" : "");
  t.rate = p.optional_number("rate", rate_doc, Check::positive(), "Hz");
  if (t.rate && p.has("time")) p.fail("rate", "give either 'time' (a column) or 'rate', not both");
  t.time_scale = p.number("time_scale", 1.0, "seconds per unit of the time column (0.001 for ms)",
                          Check::positive(), "s");
  t.max_skipped_share = p.number(
      "max_skipped_share", 0.01,
      "the run fails when a larger share of the data rows is skipped (time not increasing, "
      "missing or infinite; malformed rows with skip_bad_rows); 1: never",
      Check::range(0.0, 1.0));
  t.start = p.optional_number("start", "first time delivered (earlier rows are skipped)", {}, "s");
  t.stop = p.optional_number("stop", "the run ends after this time", {}, "s");
  if (t.start && t.stop && *t.stop < *t.start) p.fail("stop", "must not be before 'start'");

  const Params out = p.child("outputs", "one output port per entry: {type, columns, scale}");
  std::vector<std::string> names = out.keys();
  if (out.describing()) names = {"<port>"};
  if (names.empty()) {
    p.fail("outputs",
           "at least one output is needed, e.g. {accel: {type: vector3, columns: "
           "[ax, ay, az]}}");
  }
  for (const std::string& name : names) {
    t.outputs.push_back(parse_output(out.child(name, "an output port"), node, name));
    if (out.describing()) break;
  }
  return t;
}

TableSource::~TableSource() = default;

void TableSource::configure_table(TableSourceParams&& t, TableSourceText text, Ports& ports) {
  rate_ = t.rate;
  time_scale_ = t.time_scale;
  max_skipped_share_ = t.max_skipped_share;
  start_time_ = t.start;
  stop_time_ = t.stop;
  text_ = std::move(text);
  columns_.clear();
  if (!rate_) {
    columns_.push_back({std::move(t.time_column), t.time_where, "nodes." + name() + ".params.time",
                        "; set 'time' to the time column, or 'rate' if there is none"});
  }
  outputs_.clear();
  for (TableColumns& c : t.outputs) {
    auto& o = *outputs_.emplace_back(std::make_unique<Output>(std::move(c)));
    o.first_cell = columns_.size();
    for (const auto& column : o.columns) {
      columns_.push_back({column, o.columns_where, o.columns_key, ""});
    }
    ports.output(o.name, o.type, o.port, "columns " + join(o.columns));
  }
}

ConfigError TableSource::missing_column(const TableColumnRef& c, const std::string& table,
                                        const std::vector<std::string>& names) {
  return ConfigError(
      c.where, c.key,
      "column '" + c.name + "' is not in " + table + " (" + join(names) + ")" + c.hint);
}

void TableSource::reset() {
  rewind(columns_);
  for (auto& o : outputs_) o->invalid = 0;
  pending_row_.assign(columns_.size(), 0.0);
  deliver_row_.assign(columns_.size(), 0.0);
  row_ = {};
  rows_read_ = 0;
  have_last_ = clock_ = primed_ = pending_ = false;
  delivered_ = non_increasing_ = missing_time_ = infinite_time_ = before_start_ = superseded_ = 0;
  malformed_ = dropped_ = 0;
  first_missing_time_ = first_infinite_time_ = first_non_increasing_ = 0;
}

std::int64_t TableSource::skipped() const {
  return non_increasing_ + missing_time_ + infinite_time_ + malformed_;
}

bool TableSource::read_row() {
  // What is dropped on the way to the next row: rows skipped for their stamps or as malformed
  // (Tick::dropped; rows before `start` are not a loss).
  const std::int64_t lost_before = skipped();
  for (;;) {
    const bool more = next_row(row_);
    malformed_ = row_.malformed;
    if (!more) {
      check_skipped_share();
      return false;
    }
    ++rows_read_;
    const double t = rate_ ? static_cast<double>(rows_read_ + malformed_ - 1) / *rate_
                           : row_.cells[0] * time_scale_;
    if (!std::isfinite(t)) {  // an empty or NaN cell is missing; ±inf is a stamp, but absurd
      std::int64_t& count = std::isnan(t) ? missing_time_ : infinite_time_;
      std::int64_t& first = std::isnan(t) ? first_missing_time_ : first_infinite_time_;
      if (count++ == 0) first = place();
      continue;
    }
    if (have_last_ && !(t > last_time_)) {
      if (non_increasing_++ == 0) first_non_increasing_ = place();
      continue;
    }
    last_time_ = t;
    have_last_ = true;
    if (start_time_ && t < *start_time_) {
      ++before_start_;
      continue;
    }
    if (stop_time_ && t > *stop_time_) return false;
    row_time_ = t;
    dropped_ = skipped() - lost_before;
    return true;
  }
}

void TableSource::check_skipped_share() const {
  const std::int64_t skipped_rows = skipped();
  const std::int64_t rows = skipped_rows + delivered_ + before_start_ + superseded_;
  if (skipped_rows == 0 || static_cast<double>(skipped_rows) <= max_skipped_share_ * rows) return;
  std::string first;
  const auto add = [&](std::int64_t count, std::int64_t at, const char* what) {
    if (count == 0) return;
    first += (first.empty() ? "" : "; ") + std::to_string(count) + " " + what + ", the first at " +
             text_.place + " " + std::to_string(at);
  };
  add(non_increasing_, first_non_increasing_, "with a time that does not increase");
  add(missing_time_, first_missing_time_, "with the time missing");
  add(infinite_time_, first_infinite_time_, "with an infinite time");
  if (malformed_ > 0) {
    first += (first.empty() ? "" : "; ") + std::to_string(malformed_) + " malformed (" +
             malformed_reason() + ")";
  }
  char share[64];
  std::snprintf(share, sizeof share, "%.1f %% of %lld data rows, above max_skipped_share %g %%",
                100.0 * static_cast<double>(skipped_rows) / static_cast<double>(rows),
                static_cast<long long>(rows), 100.0 * max_skipped_share_);
  throw std::runtime_error(text_.source + ": " + std::to_string(skipped_rows) + " rows skipped (" +
                           share + "): " + first + ". " + text_.advice);
}

void TableSource::publish(std::span<const double> cells, double t) {
  for (auto& o : outputs_) {
    auto v = o->port.value();
    bool ok = true;
    for (int i = 0; i < o->type.dim; ++i) {
      const double cell = cells[o->first_cell + static_cast<std::size_t>(i)];
      ok = ok && std::isfinite(cell);
      v[i] = o->scale[i] * cell;
    }
    if (ok) {
      o->port.mark(t);
    } else {
      o->port.invalidate(t);
      ++o->invalid;
    }
  }
  ++delivered_;
}

bool TableSource::advance(double* time) {
  clock_ = true;
  if (!read_row()) return false;
  publish(row_.cells, row_time_);
  *time = row_time_;
  return true;
}

void TableSource::step(const Tick& tick) {
  if (clock_) return;  // the clock's outputs were set by advance()
  const auto take = [&] {
    pending_ = read_row();
    if (pending_) {
      std::copy(row_.cells.begin(), row_.cells.end(), pending_row_.begin());
      pending_time_ = row_time_;
    }
  };
  if (!primed_) {
    take();
    primed_ = true;
  }
  // Deliver the latest row at or before the tick; rows it supersedes are dropped and counted.
  bool have = false;
  double time = 0.0;
  while (pending_ && pending_time_ <= tick.time) {
    if (have) ++superseded_;
    std::swap(deliver_row_, pending_row_);  // no allocation: both hold one row
    time = pending_time_;
    have = true;
    take();
  }
  if (have) {
    publish(deliver_row_, time);
  } else {
    for (auto& o : outputs_) o->port.invalidate(tick.time);
  }
}

void TableSource::report(Report& r) const {
  r.count("rows delivered", delivered_);
  for (const auto& o : outputs_) {
    if (o->invalid > 0) r.count(o->name + ": invalid (missing cells)", o->invalid);
  }
  if (malformed_ > 0) r.count("malformed rows skipped", malformed_, malformed_reason());
  if (non_increasing_ > 0) r.count("rows skipped: time not increasing", non_increasing_);
  const auto first_at = [&](std::int64_t at) {
    return "first at " + text_.place + " " + std::to_string(at);
  };
  if (missing_time_ > 0) {
    r.count("rows skipped: time missing", missing_time_, first_at(first_missing_time_));
  }
  if (infinite_time_ > 0) {
    r.count("rows skipped: time infinite", infinite_time_, first_at(first_infinite_time_));
  }
  if (before_start_ > 0) r.count("rows before start", before_start_);
  if (superseded_ > 0) r.count("rows dropped: several before one tick", superseded_);
}

}  // namespace fusegraph
