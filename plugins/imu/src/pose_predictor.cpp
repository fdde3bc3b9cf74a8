#include "pose_predictor.hpp"

namespace lvio::imu {

PosePredictor::PosePredictor(const FactorGraph& graph, VariableId gravity, double gravity_magnitude,
                             Timestamp max_extrapolation)
    : graph_(graph), gravity_(gravity), g_(gravity_magnitude), max_extrapolation_(max_extrapolation) {}

void PosePredictor::rebase(KeyframeId id, Timestamp stamp) {
  std::lock_guard<std::mutex> lock(mutex_);
  while (!bases_.empty() && bases_.back().stamp >= stamp) bases_.pop_back();  // a re-initialization went back
  bases_.push_back({id, stamp});
  while (bases_.size() > kBases) bases_.pop_front();
  // Keep one sample at or before the oldest base so the interval's start can be interpolated.
  while (samples_.size() > 1 && samples_[1].t <= bases_.front().stamp) samples_.pop_front();
}

void PosePredictor::add_sample(const StampedSample& s) {
  std::lock_guard<std::mutex> lock(mutex_);
  samples_.push_back(s);
  // Bounded even if keyframes stop coming (vision lost): ten minutes at 200 Hz, after which the start of the
  // interval is gone and predict() declines rather than growing memory without end.
  if (samples_.size() > 120000) samples_.pop_front();
}

std::optional<Eigen::Isometry3d> PosePredictor::predict(Timestamp t) const {
  std::deque<StampedSample> samples;
  KeyframeId base;
  Timestamp base_stamp;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (samples_.empty() || bases_.empty() || t < bases_.front().stamp || t - samples_.back().t > max_extrapolation_)
      return std::nullopt;
    auto b = bases_.rbegin();
    while (b->stamp > t) ++b;  // the oldest is at or before t
    base = b->id;
    base_stamp = b->stamp;
    // From the last sample at or before the base: the ones before it are not needed here.
    auto first = samples_.begin();
    while (std::next(first) != samples_.end() && std::next(first)->t <= base_stamp) ++first;
    samples.assign(first, samples_.end());
  }
  const auto kf = graph_.keyframe(base);
  const auto dir = graph_.variable_value(gravity_);
  if (!kf || !dir || dir->size() != 3) return std::nullopt;
  if (t == base_stamp) return kf->pose();
  // Beyond the last sample the motion is extrapolated with that sample held (zero-order hold).
  if (samples.back().t < t) samples.push_back({t, samples.back().acc, samples.back().gyr});
  NoiseDensities unused;  // the covariance is not needed here, only the deltas
  const auto pre = preintegrate(samples, base_stamp, t, kf->accel_bias, kf->gyro_bias, unused);
  if (!pre) return std::nullopt;
  const Eigen::Vector3d g = g_ * Eigen::Vector3d((*dir)[0], (*dir)[1], (*dir)[2]);
  const NavState e = pre->predict({kf->rotation, kf->position, kf->velocity}, kf->accel_bias, kf->gyro_bias, g);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = e.q.toRotationMatrix();
  T.translation() = e.p;
  return T;
}

}  // namespace lvio::imu
