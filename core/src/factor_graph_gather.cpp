// What a local solve takes from the graph: its window, the factors on it, and copies of the blocks they touch.
#include <algorithm>
#include <functional>
#include <stdexcept>
#include <utility>

#include "factor_graph_impl.hpp"

namespace lvio {

WindowCopy FactorGraph::Impl::copy_window(const SolverSettings& settings, SolveReport& report) {
  WindowCopy w;
  for (const auto& [name, o] : families) {
    w.families.emplace(name, o);
    w.family_names.push_back(name);
  }
  // The newest window_size keyframes, plus any never solved yet: when solves are coalesced under load, a
  // keyframe must not slide out of the window without having been optimized once.
  auto it = keyframes.rbegin();
  for (int n = 0; it != keyframes.rend(); ++it, ++n) {
    if (n >= settings.window_size && it->first <= last_local_solved) break;
    w.free.insert(it->first);
  }
  if (!keyframes.empty()) last_local_solved = keyframes.rbegin()->first;

  // The window slides before its factors are gathered: what leaves it is folded into the prior (marginalize)
  // or stays with the leaving keyframes fixed (fix), and what no solve can reach again is freed.
  if (!w.free.empty()) {
    if (settings.old_keyframes == OldKeyframes::Marginalize)
      marginalize_before(*w.free.begin(), settings.anchor_first_keyframe);
    report.departures = retire_before(*w.free.begin());
    auto oldest = keyframes.find(*w.free.begin());
    if (w.free.size() >= static_cast<std::size_t>(settings.window_size) && oldest != keyframes.begin())
      w.leaving_predecessor = Eigen::Quaterniond(std::prev(oldest)->second.values.data());
    for (const std::string& why : std::exchange(marginalization_failures, {}))
      report.message += "marginalization skipped: " + why + "; ";
  }

  // Most factors in a row share a family: its number is looked up when the name changes.
  std::vector<bool> wanted;
  for (const auto& [name, o] : families) wanted.push_back(o.weight != 0.0 && o.in_local);
  const std::string* last_family = nullptr;
  int last_number = 0;
  auto family_number = [&](const FactorEntry& f) {
    if (!last_family || f.family != *last_family) {
      last_family = &f.family;
      auto at = std::lower_bound(w.family_names.begin(), w.family_names.end(), f.family);
      if (at == w.family_names.end() || *at != f.family) throw std::logic_error("factor of unknown family " + f.family);
      last_number = static_cast<int>(at - w.family_names.begin());
    }
    return last_number;
  };
  auto by_id = [](const Indexed& x, const Indexed& y) { return x.id < y.id; };
  auto same_id = [](const Indexed& x, const Indexed& y) { return x.id == y.id; };

  // The free keyframes' lists, merged in id order; a factor on two of them is in both.
  std::vector<Indexed> window, merged;
  for (KeyframeId k : w.free) {
    auto owner = factors_of.find({VariableRef::Kind::Keyframe, k});
    if (owner == factors_of.end()) continue;
    const FactorList& list = owner->second;
    merged.resize(window.size() + list.size());
    std::merge(window.begin(), window.end(), list.begin(), list.end(), merged.begin(), by_id);
    window.swap(merged);
  }
  window.erase(std::unique(window.begin(), window.end(), same_id), window.end());

  // A window's factors name a few dozen keyframe blocks tens of thousands of times, and variables a few times
  // each: the keyframe blocks go to a small sorted vector searched in place, the variables to one sorted once.
  std::vector<VariableRef> keyframe_blocks, variable_blocks;
  // Factors in a row mostly name the same keyframe blocks as the one before (a landmark's views, a keyframe pair's
  // lidar points): those are known already.
  const std::vector<VariableRef>* previous = nullptr;
  auto note = [&](const std::vector<VariableRef>& refs) {
    bool as_before = previous && previous->size() == refs.size();
    for (std::size_t k = 0; as_before && k < refs.size(); ++k)
      as_before = refs[k].kind != VariableRef::Kind::Keyframe || refs[k] == (*previous)[k];
    previous = &refs;
    for (const VariableRef& r : refs) {
      if (r.kind == VariableRef::Kind::Keyframe) {
        if (as_before) continue;
        auto at = std::lower_bound(keyframe_blocks.begin(), keyframe_blocks.end(), r);
        if (at == keyframe_blocks.end() || !(*at == r)) keyframe_blocks.insert(at, r);
      } else {
        variable_blocks.push_back(r);
      }
    }
  };
  // Keyframe blocks sort before variables (VariableRef orders by kind first).
  auto collect_touched = [&] {
    std::sort(variable_blocks.begin(), variable_blocks.end());
    variable_blocks.erase(std::unique(variable_blocks.begin(), variable_blocks.end()), variable_blocks.end());
    w.touched.assign(keyframe_blocks.begin(), keyframe_blocks.end());
    w.touched.insert(w.touched.end(), variable_blocks.begin(), variable_blocks.end());
  };
  auto copy = [&](const Indexed& x, int family) {
    const FactorEntry& f = *x.entry;
    w.residuals.push_back({x.id, family, f.cost, w.refs.size(), f.refs.size()});
    w.refs.insert(w.refs.end(), f.refs.begin(), f.refs.end());
    note(f.refs);
  };
  // One pass over the window's entries, which sit in the factor map's nodes, each with its blocks in a vector of
  // its own: two dependent cache misses per factor, so the pass asks for entries and their blocks a few ahead.
  w.residuals.reserve(window.size());
  w.refs.reserve(5 * window.size());  // a visual factor's five blocks, the most of any
  constexpr std::size_t kAhead = 8;
  for (std::size_t i = 0; i < window.size(); ++i) {
    if (i + 2 * kAhead < window.size()) __builtin_prefetch(window[i + 2 * kAhead].entry);
    if (i + kAhead < window.size()) __builtin_prefetch(window[i + kAhead].entry->refs.data());
    const int family = family_number(*window[i].entry);
    if (wanted[family]) copy(window[i], family);
  }
  collect_touched();
  std::vector<Indexed> extra;
  auto is_touched = [&](const VariableRef& v) { return std::binary_search(w.touched.begin(), w.touched.end(), v); };
  for (const VariableRef& r : w.touched) {
    if (r.kind != VariableRef::Kind::Variable) continue;
    auto vo = variable_only_of.find(r.id);
    if (vo == variable_only_of.end()) continue;
    for (const Indexed& x : vo->second) {
      const FactorEntry& f = *x.entry;
      if (wanted[family_number(f)] && std::all_of(f.refs.begin(), f.refs.end(), is_touched)) extra.push_back(x);
    }
  }
  for (FactorId id : floating) {
    const FactorEntry& f = factors.at(id);
    if (wanted[family_number(f)]) extra.push_back({id, &f});
  }
  // Factors enter the problem in id order, whichever index found them.
  std::sort(extra.begin(), extra.end(), by_id);
  extra.erase(std::unique(extra.begin(), extra.end(), same_id), extra.end());
  for (const Indexed& x : extra) copy(x, family_number(*x.entry));
  collect_touched();

  for (const VariableRef& r : w.touched) {
    SolveBlock b;
    if (r.kind == VariableRef::Kind::Keyframe) {
      const auto& kf = keyframes.at(r.id);
      const int off = state_block_offset(r.block);
      b.values.assign(kf.values.begin() + off, kf.values.begin() + off + state_block_size(r.block));
      b.manifold = r.block == StateBlock::Rotation ? quaternion.get() : nullptr;
      const bool anchored = settings.anchor_first_keyframe && r.id == first_keyframe &&
                            (r.block == StateBlock::Rotation || r.block == StateBlock::Position);
      b.constant = !w.free.count(r.id) || kf.constant.count(r.block) || anchored;
    } else {
      const auto& v = variables.at(r.id);
      b.values = v.values;
      b.manifold = v.manifold.get();
      b.constant = v.constant;
      if (v.manifold) w.manifold_owners.push_back(v.manifold);
    }
    w.blocks.emplace_hint(w.blocks.end(), r, std::move(b));
  }
  return w;
}

}  // namespace lvio
