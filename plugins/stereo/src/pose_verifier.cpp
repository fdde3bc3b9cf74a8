#include "pose_verifier.hpp"

#include <opencv2/calib3d.hpp>
#include <cmath>
#include <opencv2/core/eigen.hpp>

namespace lvio::stereo {

std::optional<PnpResult> PoseVerifier::solve(const std::vector<Eigen::Vector3d>& world,
                                             const std::vector<Eigen::Vector2d>& pixels, const PinholeK& k,
                                             const Eigen::Isometry3d& T_world_cam_guess) const {
  if (world.size() < 6 || world.size() != pixels.size()) return std::nullopt;
  auto best = attempt(world, pixels, k, &T_world_cam_guess);
  // RANSAC seeded by the prediction can settle on a wrong consensus (on the simulated drive, 2 inliers of 215
  // consistent KLT tracks, and tracking was lost); a minimal solver without the seed then gets its chance.
  if (!best || 2 * best->inliers < static_cast<int>(world.size())) {
    auto unseeded = attempt(world, pixels, k, nullptr);
    if (unseeded && (!best || unseeded->inliers > best->inliers)) best = std::move(unseeded);
  }
  return best;
}

std::optional<PnpResult> PoseVerifier::attempt(const std::vector<Eigen::Vector3d>& world,
                                               const std::vector<Eigen::Vector2d>& pixels, const PinholeK& k,
                                               const Eigen::Isometry3d* T_world_cam_guess) const {
  std::vector<cv::Point3d> obj(world.size());
  std::vector<cv::Point2d> img(world.size());
  for (std::size_t i = 0; i < world.size(); ++i) {
    obj[i] = {world[i].x(), world[i].y(), world[i].z()};
    img[i] = {pixels[i].x(), pixels[i].y()};
  }
  const cv::Matx33d K(k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  cv::Mat R, rvec, tvec;
  if (T_world_cam_guess) {
    const Eigen::Isometry3d guess = T_world_cam_guess->inverse();
    cv::eigen2cv(Eigen::Matrix3d(guess.rotation()), R);
    cv::Rodrigues(R, rvec);
    cv::eigen2cv(Eigen::Vector3d(guess.translation()), tvec);
  }
  std::vector<int> inliers;
  // The prediction is good to a few pixels, so iterative PnP from it converges where minimal solvers would need
  // many more samples to find the same consensus; without one, AP3P samples do.
  if (!cv::solvePnPRansac(obj, img, K, cv::noArray(), rvec, tvec, T_world_cam_guess != nullptr, o_.iterations,
                          static_cast<float>(o_.reprojection), o_.confidence, inliers,
                          T_world_cam_guess ? cv::SOLVEPNP_ITERATIVE : cv::SOLVEPNP_AP3P) ||
      inliers.size() < 6)
    return std::nullopt;
  // Refine on the RANSAC inliers, then again on those within the tight threshold: the loose RANSAC gate keeps
  // points through fast motion, but a least-squares fit over 10 px errors would carry their noise into the pose.
  auto refine = [&](const std::vector<int>& use) {
    std::vector<cv::Point3d> o;
    std::vector<cv::Point2d> m;
    for (int i : use) {
      o.push_back(obj[static_cast<std::size_t>(i)]);
      m.push_back(img[static_cast<std::size_t>(i)]);
    }
    cv::solvePnPRefineLM(o, m, K, cv::noArray(), rvec, tvec);
  };
  refine(inliers);
  std::vector<cv::Point2d> projected;
  cv::projectPoints(obj, rvec, tvec, K, cv::noArray(), projected);
  std::vector<int> tight;
  for (std::size_t i = 0; i < obj.size(); ++i)
    if (std::hypot(projected[i].x - img[i].x, projected[i].y - img[i].y) <= o_.refine_threshold)
      tight.push_back(static_cast<int>(i));
  if (tight.size() >= 6) refine(tight);

  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d Re;
  Eigen::Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(tvec, te);
  Eigen::Isometry3d T_cam_world = Eigen::Isometry3d::Identity();
  T_cam_world.linear() = Re;
  T_cam_world.translation() = te;

  PnpResult r;
  r.T_world_cam = T_cam_world.inverse();
  r.inlier.assign(world.size(), false);
  const double max2 = o_.reprojection * o_.reprojection;
  for (std::size_t i = 0; i < world.size(); ++i) {
    const Eigen::Vector3d P = T_cam_world * world[i];
    if (P.z() <= 0) continue;
    const Eigen::Vector2d u(k.fx * P.x() / P.z() + k.cx, k.fy * P.y() / P.z() + k.cy);
    if ((u - pixels[i]).squaredNorm() <= max2) {
      r.inlier[i] = true;
      ++r.inliers;
    }
  }
  return r;
}

}  // namespace lvio::stereo
