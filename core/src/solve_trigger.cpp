#include "solve_trigger.hpp"

#include <algorithm>

namespace lvio {

SolveTrigger::SolveTrigger(std::function<void()> on_ready) : on_ready_(std::move(on_ready)) {}

void SolveTrigger::open(KeyframeId id, Timestamp stamp, const std::vector<Owner>& owed) {
  bool moved;
  {
    std::lock_guard lock(m_);
    Open& o = open_[id];
    o.stamp = stamp;
    o.opened = Clock::now();
    if (!closed_)
      for (const Owner& who : owed) o.answers.emplace(who, Answer::Pending);
    moved = advance();
  }
  notify(moved);
}

void SolveTrigger::defer(KeyframeId id, const Owner& who) {
  std::lock_guard lock(m_);
  auto it = open_.find(id);
  if (it == open_.end()) return;
  auto a = it->second.answers.find(who);
  if (a != it->second.answers.end() && a->second == Answer::Pending) a->second = Answer::Deferred;
}

void SolveTrigger::handled(KeyframeId id, const Owner& who) {
  bool moved = false;
  {
    std::lock_guard lock(m_);
    auto it = open_.find(id);
    if (it == open_.end()) return;
    auto a = it->second.answers.find(who);
    if (a == it->second.answers.end() || a->second != Answer::Pending) return;
    a->second = Answer::Done;
    moved = advance();
  }
  notify(moved);
}

void SolveTrigger::answered(KeyframeId id, const Owner& who) {
  bool moved = false;
  {
    std::lock_guard lock(m_);
    auto it = open_.find(id);
    if (it == open_.end()) return;
    auto a = it->second.answers.find(who);
    if (a == it->second.answers.end()) return;
    a->second = Answer::Done;
    moved = advance();
  }
  notify(moved);
}

void SolveTrigger::release(const Owner& who) {
  bool moved;
  {
    std::lock_guard lock(m_);
    for (auto& [id, o] : open_) {
      auto a = o.answers.find(who);
      if (a != o.answers.end()) a->second = Answer::Done;
    }
    moved = advance();
  }
  notify(moved);
}

void SolveTrigger::close() {
  bool moved;
  {
    std::lock_guard lock(m_);
    closed_ = true;
    for (auto& [id, o] : open_)
      for (auto& [who, a] : o.answers) a = Answer::Done;
    moved = advance();
  }
  notify(moved);
}

std::vector<SolveTrigger::Owner> SolveTrigger::expire_data(Timestamp stamp, double wait_s) {
  const Timestamp horizon = stamp - from_seconds(wait_s);
  return expire([&](const Open& o) { return o.stamp < horizon; });
}

std::vector<SolveTrigger::Owner> SolveTrigger::expire_wall(Clock::time_point now, double wait_s) {
  const auto wait = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait_s));
  return expire([&](const Open& o) { return o.opened + wait <= now; });
}

std::vector<SolveTrigger::Owner> SolveTrigger::expire(const std::function<bool(const Open&)>& due) {
  std::vector<Owner> expired;
  bool moved;
  {
    std::lock_guard lock(m_);
    for (auto& [id, o] : open_) {
      if (!due(o)) continue;
      for (auto& [who, a] : o.answers)
        if (a != Answer::Done) {
          a = Answer::Done;
          expired.push_back(who);
        }
    }
    moved = advance();
  }
  notify(moved);
  return expired;
}

SolveTrigger::Clock::time_point SolveTrigger::next_wall_deadline(double wait_s) const {
  std::lock_guard lock(m_);
  auto deadline = Clock::time_point::max();
  const auto wait = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait_s));
  for (const auto& [id, o] : open_) deadline = std::min(deadline, o.opened + wait);
  return deadline;
}

KeyframeId SolveTrigger::ready_through() const {
  std::lock_guard lock(m_);
  return ready_through_;
}

bool SolveTrigger::advance() {
  bool moved = false;
  while (!open_.empty()) {
    const auto& [id, o] = *open_.begin();
    if (std::any_of(o.answers.begin(), o.answers.end(), [](const auto& a) { return a.second != Answer::Done; }))
      break;
    ready_through_ = std::max(ready_through_, id);
    open_.erase(open_.begin());
    moved = true;
  }
  return moved;
}

void SolveTrigger::notify(bool moved) {
  if (moved && on_ready_) on_ready_();
}

}  // namespace lvio
