#include "strict_map.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace fusegraph::detail {

StrictMap::StrictMap(ConfigPtr node, std::string scope)
    : node_(std::move(node)), scope_(std::move(scope)) {
  if (!node_ || node_->kind != ConfigNode::Kind::kMap) {
    const Location where = node_ ? node_->where : Location{};
    throw ConfigError(
        where, scope_,
        std::string("must be a map, got ") + (node_ ? node_->kind_name() : "nothing"));
  }
}

std::string StrictMap::key_path(std::string_view key) const {
  if (scope_.empty()) return std::string(key);
  return scope_ + "." + std::string(key);
}

bool StrictMap::has(std::string_view key) const { return node_->get(key) != nullptr; }

void StrictMap::fail(std::string_view key, const std::string& message) const {
  const ConfigPtr n = node_->get(key);
  throw ConfigError(n ? n->where : node_->where, key_path(key), message);
}

ConfigPtr StrictMap::require(std::string_view key) const {
  used_.insert(std::string(key));
  ConfigPtr n = node_->get(key);
  if (!n) throw ConfigError(node_->where, key_path(key), "missing required key");
  return n;
}

double scalar_number(const ConfigNode& node, const std::string& key) {
  if (node.kind != ConfigNode::Kind::kScalar || node.quoted) {
    throw ConfigError(node.where, key,
                      std::string("must be a number, got ") +
                          (node.quoted ? "a quoted string" : node.kind_name()));
  }
  const std::string& s = node.scalar;
  const char* begin = s.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (s.empty() || end != begin + s.size()) {
    throw ConfigError(node.where, key, "must be a number, got '" + s + "'");
  }
  if (!std::isfinite(v)) throw ConfigError(node.where, key, "must be finite, got '" + s + "'");
  return v;
}

double StrictMap::number(std::string_view key) const {
  return scalar_number(*require(key), key_path(key));
}

std::optional<double> StrictMap::optional_number(std::string_view key) const {
  if (!has(key)) {
    used_.insert(std::string(key));
    return std::nullopt;
  }
  return number(key);
}

long StrictMap::integer(std::string_view key) const {
  const ConfigPtr n = require(key);
  const double v = scalar_number(*n, key_path(key));
  if (v != std::floor(v) || std::fabs(v) > 1e15) {
    throw ConfigError(n->where, key_path(key), "must be an integer, got '" + n->scalar + "'");
  }
  return static_cast<long>(v);
}

bool StrictMap::boolean(std::string_view key, bool def) const {
  used_.insert(std::string(key));
  const ConfigPtr n = node_->get(key);
  if (!n) return def;
  if (n->kind == ConfigNode::Kind::kScalar && !n->quoted) {
    if (n->scalar == "true" || n->scalar == "True") return true;
    if (n->scalar == "false" || n->scalar == "False") return false;
  }
  throw ConfigError(n->where, key_path(key), "must be true or false, got '" + n->scalar + "'");
}

std::string StrictMap::text(std::string_view key) const {
  const ConfigPtr n = require(key);
  if (n->kind != ConfigNode::Kind::kScalar) {
    throw ConfigError(n->where, key_path(key), std::string("must be text, got ") + n->kind_name());
  }
  return n->scalar;
}

std::string StrictMap::optional_text(std::string_view key) const {
  if (!has(key)) {
    used_.insert(std::string(key));
    return {};
  }
  return text(key);
}

std::vector<std::string> StrictMap::texts(std::string_view key) const {
  used_.insert(std::string(key));
  const ConfigPtr n = node_->get(key);
  std::vector<std::string> out;
  if (!n) return out;
  if (n->kind == ConfigNode::Kind::kScalar) return {n->scalar};
  if (n->kind != ConfigNode::Kind::kSequence) {
    throw ConfigError(n->where, key_path(key), "must be a list of text");
  }
  for (const auto& item : n->items) {
    if (item->kind != ConfigNode::Kind::kScalar) {
      throw ConfigError(item->where, key_path(key), "must be a list of text");
    }
    out.push_back(item->scalar);
  }
  return out;
}

std::optional<Eigen::Matrix3d> StrictMap::matrix3(std::string_view key) const {
  used_.insert(std::string(key));
  const ConfigPtr n = node_->get(key);
  if (!n) return std::nullopt;
  const std::string k = key_path(key);
  if (n->kind != ConfigNode::Kind::kSequence || n->items.size() != 3) {
    throw ConfigError(n->where, k, "must be a 3x3 matrix written as three rows [[..],[..],[..]]");
  }
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    const ConfigNode& row = *n->items[r];
    if (row.kind != ConfigNode::Kind::kSequence || row.items.size() != 3) {
      throw ConfigError(row.where, k, "row " + std::to_string(r) + " must have 3 numbers");
    }
    for (int c = 0; c < 3; ++c) m(r, c) = scalar_number(*row.items[c], k);
  }
  return m;
}

StrictMap StrictMap::child(std::string_view key) const {
  return StrictMap(require(key), key_path(key));
}

std::vector<std::pair<ConfigPtr, std::string>> StrictMap::list(std::string_view key) const {
  const ConfigPtr n = require(key);
  if (n->kind != ConfigNode::Kind::kSequence) {
    throw ConfigError(n->where, key_path(key),
                      std::string("must be a list, got ") + n->kind_name());
  }
  std::vector<std::pair<ConfigPtr, std::string>> out;
  for (size_t i = 0; i < n->items.size(); ++i) {
    out.emplace_back(n->items[i], key_path(key) + "[" + std::to_string(i) + "]");
  }
  return out;
}

void StrictMap::finish() const {
  for (const auto& [k, v] : node_->map) {
    if (!used_.count(k)) throw ConfigError(v->where, key_path(k), "unknown key");
  }
}

std::string yaml_quote(const std::string& s) {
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

std::string yaml_number(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  std::string s(buf, res.ptr);
  // Keep it a YAML float-looking token that strtod reads back: "1e-05" etc. are fine.
  return s;
}

}  // namespace fusegraph::detail
