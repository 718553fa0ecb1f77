// Params: nested maps, lists of maps, free-form keys and the unknown-key check over the tree.
#include <algorithm>

#include "fusegraph/params.hpp"
#include "params_state.hpp"

namespace fusegraph {
namespace {

// The state of a nested map at `node` (may be null): errors say `scope`, docs say `doc_prefix`.
std::shared_ptr<Params::State> nested_state(const Params::State& parent, ConfigPtr node,
                                            std::string scope, std::string doc_prefix) {
  auto st = std::make_shared<Params::State>();
  st->node = std::move(node);
  st->scope = std::move(scope);
  st->base_dir = parent.base_dir;
  st->describing = parent.describing;
  st->doc_prefix = std::move(doc_prefix);
  st->root = parent.root;
  return st;
}

bool is_used(const Params::State& st, const std::string& key) {
  return std::find(st.used.begin(), st.used.end(), key) != st.used.end();
}

}  // namespace

Params Params::child(std::string_view key, std::string_view description) const {
  record(state_->root, state_->doc_prefix,
         {std::string(key), "map", "{}", "", std::string(description), false});
  auto v = find(key);
  if (v && v->kind != ConfigNode::Kind::kMap) {
    fail(key, std::string("expected a map, got ") + v->kind_name());
  }
  auto st = nested_state(*state_, v, qualified(state_->scope, key),
                         state_->doc_prefix + std::string(key) + ".");
  state_->children.push_back(st);
  return Params(st);
}

std::vector<Params> Params::maps(std::string_view key, std::string_view description,
                                 std::size_t min_count) const {
  record(state_->root, state_->doc_prefix,
         {std::string(key), "list of maps", min_count > 0 ? "" : "[]", "", std::string(description),
          min_count > 0});
  const std::string doc_prefix = state_->doc_prefix + std::string(key) + "[].";
  std::vector<Params> out;
  if (describing()) {  // one element, so that its getters document the element's fields
    auto st = nested_state(*state_, nullptr, qualified(state_->scope, key) + "[]", doc_prefix);
    state_->children.push_back(st);
    out.push_back(Params(st));
    return out;
  }
  auto v = find(key);
  if (v && v->kind != ConfigNode::Kind::kSequence) {
    fail(key, std::string("expected a list of maps, got ") + v->kind_name());
  }
  const std::size_t count = v ? v->items.size() : 0;
  if (count < min_count) {
    fail(key, v ? "needs at least " + std::to_string(min_count) +
                      (min_count == 1 ? " entry" : " entries") + ", got " + std::to_string(count)
                : std::string("required list is missing"));
  }
  for (std::size_t i = 0; i < count; ++i) {
    const ConfigPtr& item = v->items[i];
    const std::string scope = qualified(state_->scope, key) + "[" + std::to_string(i) + "]";
    if (item->kind != ConfigNode::Kind::kMap) {
      throw ConfigError(item->where, scope,
                        std::string("expected a map, got ") + item->kind_name());
    }
    auto st = nested_state(*state_, item, scope, doc_prefix);
    state_->children.push_back(st);
    out.push_back(Params(st));
  }
  return out;
}

std::vector<std::string> Params::keys() const {
  std::vector<std::string> out;
  if (!state_->node) return out;
  for (const auto& [k, v] : state_->node->map) {
    out.push_back(k);
    if (!is_used(*state_, k)) state_->used.push_back(k);
  }
  return out;
}

void Params::check_all_used() const {
  if (state_->node) {
    for (const auto& [k, v] : state_->node->map) {
      if (is_used(*state_, k)) continue;
      std::string known;
      for (const auto& d : state_->root->docs) {
        if (d.key.rfind(state_->doc_prefix, 0) == 0 &&
            d.key.find('.', state_->doc_prefix.size()) == std::string::npos) {
          known += (known.empty() ? "" : ", ") + d.key.substr(state_->doc_prefix.size());
        }
      }
      throw ConfigError(
          v->where, qualified(state_->scope, k),
          "unknown parameter" +
              (known.empty() ? std::string(" (this node takes none)") : " (known: " + known + ")"));
    }
  }
  for (const auto& c : state_->children) Params(c).check_all_used();
}

}  // namespace fusegraph
