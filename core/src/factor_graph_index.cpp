// The factor graph's indexes: which factors touch each keyframe and variable, which hang on plugin variables alone,
// and which of those float free of every keyframe. Everything here runs under Impl::mutex.
#include <algorithm>

#include "factor_graph_impl.hpp"

namespace lvio {

namespace {

using Indexed = FactorGraph::Impl::Indexed;

bool id_less(const Indexed& a, const Indexed& b) { return a.id < b.id; }

void add(FactorGraph::Impl::FactorList& list, const Indexed& item) {
  if (list.empty() || list.back().id < item.id) {
    list.push_back(item);
    return;
  }
  auto at = std::lower_bound(list.begin(), list.end(), item, id_less);
  if (at == list.end() || at->id != item.id) list.insert(at, item);  // a factor naming one block twice is listed once
}

}  // namespace

void FactorGraph::Impl::link(const VariableRef& r, int delta) {
  int& n = keyframe_links[r.id];
  const bool was_unlinked = n == 0;
  n += delta;
  if (was_unlinked == (n == 0)) return;
  auto vo = variable_only_of.find(r.id);
  if (vo == variable_only_of.end()) return;
  for (const Indexed& f : vo->second) {
    if (n != 0) floating.erase(f.id);
    else if (all_unlinked(*f.entry)) floating.insert(f.id);
  }
}

void FactorGraph::Impl::insert_factor(FactorId id, FactorEntry entry) {
  const bool only_variables = variables_only(entry);
  auto& stored = factors.emplace(id, std::move(entry)).first->second;
  const Indexed item{id, &stored};
  for (const VariableRef& r : stored.refs) add(factors_of[{r.kind, r.id}], item);
  if (only_variables) {
    for (const VariableRef& r : stored.refs) add(variable_only_of[r.id], item);
    if (all_unlinked(stored)) floating.insert(id);
  } else {
    for (const VariableRef& r : stored.refs)
      if (r.kind == VariableRef::Kind::Variable) link(r, +1);
  }
}

void FactorGraph::Impl::erase_factors(const std::vector<FactorId>& ids, bool retiring) {
  // Each owner's list is filtered once for all of its factors that go: a keyframe retires hundreds at a time, and
  // erasing them one by one would shift its list as many times.
  std::map<Owner, std::vector<FactorId>> leaving;
  for (FactorId id : ids) {
    auto it = factors.find(id);
    if (it == factors.end()) continue;
    const bool only_variables = variables_only(it->second);
    for (const VariableRef& r : it->second.refs) {
      leaving[{r.kind, r.id}].push_back(id);
      if (r.kind != VariableRef::Kind::Variable) continue;
      if (only_variables) {
        auto vo = variable_only_of.find(r.id);
        if (vo != variable_only_of.end()) {
          auto& items = vo->second;
          auto at = std::lower_bound(items.begin(), items.end(), Indexed{id, nullptr}, id_less);
          if (at != items.end() && at->id == id) items.erase(at);
          if (items.empty()) variable_only_of.erase(vo);
        }
      } else if (!retiring) {
        link(r, -1);
      }
    }
    floating.erase(id);
    factors.erase(it);
  }
  for (auto& [owner, gone] : leaving) {
    auto list = factors_of.find(owner);
    if (list == factors_of.end()) continue;
    std::sort(gone.begin(), gone.end());
    auto& items = list->second;
    items.erase(std::remove_if(items.begin(), items.end(),
                               [&](const Indexed& x) { return std::binary_search(gone.begin(), gone.end(), x.id); }),
                items.end());
    if (items.empty()) factors_of.erase(list);
  }
}

void FactorGraph::Impl::drop_factors_touching(std::uint64_t id, VariableRef::Kind kind) {
  auto owner = factors_of.find({kind, id});
  if (owner == factors_of.end()) return;
  std::vector<FactorId> ids;
  ids.reserve(owner->second.size());
  for (const Indexed& x : owner->second) ids.push_back(x.id);
  erase_factors(ids);
  if (kind == VariableRef::Kind::Variable) keyframe_links.erase(id);
}

}  // namespace lvio
