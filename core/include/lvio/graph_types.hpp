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

}  // namespace lvio
