#pragma once
// The names of what a factor graph holds: keyframe blocks, plugin variables and factors.
#include <cstdint>
#include <tuple>

#include "lvio/keyframe_state.hpp"

namespace lvio {

using VariableId = std::uint64_t;
using FactorId = std::uint64_t;

// A parameter block a factor touches: one block of a keyframe state, or a plugin-owned variable.
struct VariableRef {
  enum class Kind { Keyframe, Variable } kind = Kind::Variable;
  std::uint64_t id = 0;
  StateBlock block = StateBlock::Position;

  static VariableRef keyframe(KeyframeId kf, StateBlock b) { return {Kind::Keyframe, kf, b}; }
  static VariableRef variable(VariableId v) { return {Kind::Variable, v, StateBlock::Position}; }
  bool operator<(const VariableRef& o) const {  // inline: a solve sorts tens of thousands of them
    return std::tie(kind, id, block) < std::tie(o.kind, o.id, o.block);
  }
  bool operator==(const VariableRef& o) const { return kind == o.kind && id == o.id && block == o.block; }
};

// What a global correction that moves the window rigidly (T_new = C·T_old, WindowMotion::Follow) does to a plugin
// variable. None: nothing, for what is relative to keyframes (a landmark's inverse depth) or not geometric.
// Direction: a unit 3-vector in the world frame (the IMU's gravity) turns with C's rotation, so that the factors
// between it and the window's states keep their residuals.
enum class WorldFrame { None, Direction };

}  // namespace lvio
