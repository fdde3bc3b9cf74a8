#include "lvio/factor_graph.hpp"

#include "factor_graph_impl.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <set>
#include <stdexcept>
#include <tuple>

namespace lvio {

FactorGraph::FactorGraph(SolverSettings settings) : settings_(settings), impl_(std::make_unique<Impl>()) {
  if (settings_.window_size < 1) throw std::invalid_argument("graph.window_size must be >= 1");
  if (settings_.old_keyframes == OldKeyframes::Marginalize) impl_->families.emplace(kMarginalPriorFamily, FamilyOptions{});
}
FactorGraph::~FactorGraph() = default;

void FactorGraph::register_family(const std::string& name, const FamilyOptions& defaults) {
  validate_family_options(name, defaults);
  std::lock_guard lock(impl_->mutex);
  impl_->families.emplace(name, defaults);
}

bool FactorGraph::has_family(const std::string& name) const {
  std::lock_guard lock(impl_->mutex);
  return impl_->families.count(name) > 0;
}

void FactorGraph::set_family_weight(const std::string& name, double weight) {
  std::lock_guard lock(impl_->mutex);
  auto it = impl_->families.find(name);
  if (it == impl_->families.end()) throw std::invalid_argument("unknown factor family '" + name + "'");
  FamilyOptions o = it->second;
  o.weight = weight;
  validate_family_options(name, o);
  it->second = o;
}

void FactorGraph::set_family_options(const std::string& name, const FamilyOptions& options) {
  validate_family_options(name, options);
  std::lock_guard lock(impl_->mutex);
  impl_->families[name] = options;
}

FamilyOptions FactorGraph::family_options(const std::string& name) const {
  std::lock_guard lock(impl_->mutex);
  auto it = impl_->families.find(name);
  if (it == impl_->families.end()) throw std::invalid_argument("unknown factor family '" + name + "'");
  return it->second;
}

std::vector<std::string> FactorGraph::family_names() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<std::string> names;
  for (const auto& [name, _] : impl_->families) names.push_back(name);
  return names;
}

std::optional<KeyframeState> FactorGraph::keyframe(KeyframeId id) const {
  std::lock_guard lock(impl_->mutex);
  auto it = impl_->keyframes.find(id);
  if (it == impl_->keyframes.end()) return std::nullopt;
  KeyframeState s = it->second.meta;
  unpack_state(it->second.values, s);
  return s;
}

std::optional<KeyframeState> FactorGraph::latest_keyframe() const {
  std::lock_guard lock(impl_->mutex);
  if (impl_->keyframes.empty()) return std::nullopt;
  const auto& e = impl_->keyframes.rbegin()->second;
  KeyframeState s = e.meta;
  unpack_state(e.values, s);
  return s;
}

std::vector<KeyframeState> FactorGraph::keyframes() const {
  std::lock_guard lock(impl_->mutex);
  std::vector<KeyframeState> out;
  out.reserve(impl_->keyframes.size());
  for (const auto& [id, e] : impl_->keyframes) {
    KeyframeState s = e.meta;
    unpack_state(e.values, s);
    out.push_back(s);
  }
  return out;
}

std::size_t FactorGraph::keyframe_count() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->keyframes.size();
}

void FactorGraph::correct_keyframes(const std::map<KeyframeId, Eigen::Isometry3d>& corrected,
                                    const std::optional<Eigen::Isometry3d>& newer) {
  if (corrected.empty() && !newer) return;
  std::lock_guard solve_lock(impl_->solve_mutex);  // a local solve running now would write the old window back
  std::lock_guard lock(impl_->mutex);
  for (const auto& [id, T] : corrected)
    if (!impl_->keyframes.count(id)) throw std::invalid_argument("correct_keyframes: unknown keyframe " + std::to_string(id));
  auto pose_of = [](const Impl::KeyframeEntry& e) {
    KeyframeState s = e.meta;
    unpack_state(e.values, s);
    return s;
  };
  std::map<KeyframeId, Eigen::Isometry3d> corrections;  // C with T_new = C·T_old, per keyframe moved
  for (const auto& [id, T] : corrected) corrections[id] = T * pose_of(impl_->keyframes.at(id)).pose().inverse();
  const Eigen::Isometry3d rigid = newer ? *newer : corrections.rbegin()->second;
  const KeyframeId newest = corrected.empty() ? 0 : corrected.rbegin()->first;
  for (auto it = impl_->keyframes.upper_bound(newest); it != impl_->keyframes.end(); ++it)
    corrections[it->first] = rigid;
  for (const auto& [id, C] : corrections) {
    auto& e = impl_->keyframes.at(id);
    KeyframeState s = pose_of(e);
    s.set_pose(C * s.pose());
    s.velocity = C.linear() * s.velocity;
    e.values = pack_state(s);
  }
  // Keyframes after the newest corrected one moved rigidly: their world directions (the IMU's gravity) turn with
  // them, or their inertial factors would see the rotation. A window held in place (Hold) leaves them.
  std::optional<Eigen::Matrix3d> world_rotation;
  if (impl_->keyframes.upper_bound(newest) != impl_->keyframes.end() && rigid.linear() != Eigen::Matrix3d::Identity())
    world_rotation = rigid.linear();
  if (world_rotation)
    for (auto& [id, v] : impl_->variables)
      if (v.frame == WorldFrame::Direction)
        Eigen::Map<Eigen::Vector3d>(v.values.data()) = *world_rotation * Eigen::Vector3d(v.values.data());
  impl_->move_priors(corrections, world_rotation);
}

std::optional<std::vector<double>> FactorGraph::variable_value(VariableId id) const {
  std::lock_guard lock(impl_->mutex);
  auto it = impl_->variables.find(id);
  if (it == impl_->variables.end()) return std::nullopt;
  return it->second.values;
}

std::size_t FactorGraph::factor_count() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->factors.size();
}

std::size_t FactorGraph::factor_count(const std::string& family) const {
  std::lock_guard lock(impl_->mutex);
  return static_cast<std::size_t>(std::count_if(impl_->factors.begin(), impl_->factors.end(),
                                                [&](const auto& f) { return f.second.family == family; }));
}

std::shared_ptr<const GraphSnapshot> FactorGraph::snapshot() const {
  auto snap = std::make_shared<GraphSnapshot>();
  std::lock_guard lock(impl_->mutex);
  for (const auto& [id, e] : impl_->keyframes) {
    KeyframeState s = e.meta;
    unpack_state(e.values, s);
    snap->keyframes.emplace(id, s);
  }
  for (const auto& [id, v] : impl_->variables) snap->variables.emplace(id, v.values);
  return snap;
}

SolveReport FactorGraph::last_report() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->last;
}

}  // namespace lvio
