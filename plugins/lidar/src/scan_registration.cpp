#include "scan_registration.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>

#include "lvio/so3.hpp"

namespace lvio::lidar {
namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

// A map plane moved into the world: n_w · x + d_w = 0.
struct WorldPlane {
  Eigen::Vector3d normal;
  double offset;
};

class Problem {
 public:
  // `world` may be null when only residuals of existing correspondences are needed.
  Problem(const LocalMap& map, const std::vector<Eigen::Isometry3d>& T_world_map, const WorldMap* world,
          const RegistrationOptions& o)
      : world_(world), o_(o) {
    const auto ids = map.keyframes();
    for (std::size_t k = 0; k < ids.size(); ++k) poses_[ids[k]] = T_world_map[k];
  }

  WorldPlane to_world(const PlaneMatch& m) const {
    const Eigen::Isometry3d& T = poses_.at(m.map_keyframe);
    const Eigen::Vector3d n = T.linear() * m.plane.normal;
    return {n, m.plane.offset - n.dot(T.translation())};
  }

  // Correspondences of one kind at pose T, outliers dropped.
  // With `fit_normal`, each match also gets its neighbourhood's fitted normal (for the degeneracy analysis only).
  void associate(FeatureKind kind, const std::vector<Eigen::Vector3d>& points, const Eigen::Isometry3d& T,
                 std::vector<Correspondence>& out, bool fit_normal = false) const {
    MatchOptions match = o_.match;
    match.fit_normal = fit_normal;
    for (const auto& p : points) {
      const auto m = world_->match(kind, T * p, match);
      if (m && std::abs(m->point_distance) <= o_.max_point_distance) out.push_back({kind, p, *m});
    }
  }

  // Residual and Jacobian in y = (φ · lever, δp), world-frame left perturbation. With `surface`, the Jacobian
  // uses the neighbourhood's fitted normal instead of the 3-point plane's: the information it sums is then what
  // the surface offers, not what the noise of three points adds in every direction (on a corridor 0.0002-0.0009
  // per match along its axis against 0.04 with 3-point normals).
  double residual(const Correspondence& c, const Eigen::Isometry3d& T, Vector6* J, bool surface = false) const {
    WorldPlane w = to_world(c.match);
    if (surface) w.normal = poses_.at(c.match.map_keyframe).linear() * c.match.surface_normal;
    const Eigen::Vector3d Rp = T.linear() * c.point;
    if (J) {
      J->head<3>() = Rp.cross(w.normal) / o_.rotation_lever;
      J->tail<3>() = w.normal;
    }
    return w.normal.dot(Rp + T.translation()) + w.offset;
  }

  double huber_weight(double r) const { return std::abs(r) <= o_.huber ? 1.0 : o_.huber / std::abs(r); }

  // Information and gradient over the correspondences; returns the count used.
  std::size_t normal_equations(const std::vector<Correspondence>& cs, const Eigen::Isometry3d& T, Matrix6& H,
                               Vector6& g, bool surface = false) const {
    H.setZero();
    g.setZero();
    for (const auto& c : cs) {
      Vector6 J;
      const double r = residual(c, T, &J, surface);
      const double w = huber_weight(r);
      H.noalias() += w * J * J.transpose();
      g.noalias() += w * r * J;
    }
    return cs.size();
  }

 private:
  const WorldMap* world_;
  std::map<KeyframeId, Eigen::Isometry3d> poses_;
  const RegistrationOptions& o_;
};

void apply(Eigen::Isometry3d& T, const Vector6& y, double lever) {
  const Eigen::Vector3d phi = y.head<3>() / lever;
  if (phi.norm() > 0) T.linear() = Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix() * T.linear();
  T.translation() += y.tail<3>();
}

// One step of the two: Gauss-Newton on three of the six coordinates, with directions whose information per
// match is below the threshold removed from the update (LOAM's solution remapping).
void solve_step(const Problem& problem, FeatureKind kind, const std::vector<Eigen::Vector3d>& points,
                const std::array<int, 3>& axes, const RegistrationOptions& o, Eigen::Isometry3d& T) {
  for (int it = 0; it < o.iterations; ++it) {
    std::vector<Correspondence> cs;
    problem.associate(kind, points, T, cs);
    if (cs.size() < 10) return;
    Matrix6 H;
    Vector6 g;
    problem.normal_equations(cs, T, H, g);
    // Into the level frame, whose z is the world's up: that is where roll, pitch and z are the ground's axes.
    Matrix6 B = Matrix6::Zero();
    const Eigen::Matrix3d level = level_rotation(o.world_up);
    B.topLeftCorner<3, 3>() = level;
    B.bottomRightCorner<3, 3>() = level;
    H = B * H * B.transpose();
    g = B * g;
    Eigen::Matrix3d Hs;
    Eigen::Vector3d gs;
    for (int a = 0; a < 3; ++a) {
      gs(a) = g(axes[a]);
      for (int b = 0; b < 3; ++b) Hs(a, b) = H(axes[a], axes[b]);
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Hs);
    Eigen::Vector3d inv = Eigen::Vector3d::Zero();
    for (int a = 0; a < 3; ++a)
      if (eig.eigenvalues()(a) / static_cast<double>(cs.size()) >= o.degeneracy_threshold) inv(a) = 1.0 / eig.eigenvalues()(a);
    const Eigen::Vector3d ys = -eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose() * gs;
    Vector6 y = Vector6::Zero();
    for (int a = 0; a < 3; ++a) y(axes[a]) = ys(a);
    apply(T, B.transpose() * y, o.rotation_lever);
    if (ys.norm() < 1e-5) return;
  }
}

}  // namespace

int analyse_degeneracy(const std::vector<Correspondence>& correspondences, const LocalMap& map,
                       const std::vector<Eigen::Isometry3d>& T_world_map, const Eigen::Isometry3d& T_world_scan,
                       const RegistrationOptions& options, Vector6& eigenvalues, Matrix6& eigenvectors,
                       double* horizontal_ratio) {
  const Problem problem(map, T_world_map, nullptr, options);
  Matrix6 H;
  Vector6 g;
  const std::size_t n = problem.normal_equations(correspondences, T_world_scan, H, g, /*surface=*/true);
  if (n == 0) {
    eigenvalues.setZero();
    eigenvectors.setIdentity();
    if (horizontal_ratio) *horizontal_ratio = 0;
    return 6;
  }
  if (horizontal_ratio) {
    const Eigen::Matrix3d level = level_rotation(options.world_up);
    const Eigen::Matrix2d Ht = (level * H.bottomRightCorner<3, 3>() * level.transpose()).topLeftCorner<2, 2>();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> horizontal(Ht);
    const double strong = horizontal.eigenvalues()(1);
    *horizontal_ratio = strong > 0 ? std::max(0.0, horizontal.eigenvalues()(0)) / strong : 0.0;
  }
  const Eigen::SelfAdjointEigenSolver<Matrix6> eig(H / static_cast<double>(n));
  eigenvalues = eig.eigenvalues();
  eigenvectors = eig.eigenvectors();
  return static_cast<int>((eigenvalues.array() < options.degeneracy_threshold).count());
}

std::vector<double> degenerate_shares(const RegistrationResult& reg, const LocalMap& map,
                                      const std::vector<Eigen::Isometry3d>& T_world_map,
                                      const RegistrationOptions& options) {
  std::vector<double> shares(reg.correspondences.size(), 0.0);
  if (reg.degenerate_directions == 0) return shares;
  const Problem problem(map, T_world_map, nullptr, options);
  const auto V = reg.eigenvectors.leftCols(reg.degenerate_directions);  // eigenvalues ascend
  for (std::size_t i = 0; i < shares.size(); ++i) {
    Vector6 J;
    problem.residual(reg.correspondences[i], reg.T_world_scan, &J, /*surface=*/true);
    const double total = J.squaredNorm();
    shares[i] = total > 0 ? (V.transpose() * J).squaredNorm() / total : 0.0;
  }
  return shares;
}

RegistrationResult register_scan(const ScanFeatures& scan, const LocalMap& map,
                                 const std::vector<Eigen::Isometry3d>& T_world_map, const Eigen::Isometry3d& initial,
                                 const RegistrationOptions& options) {
  RegistrationResult res;
  res.T_world_scan = initial;
  if (map.empty()) return res;
  const WorldMap world = map.in_world(T_world_map);
  const Problem problem(map, T_world_map, &world, options);
  const std::vector<Eigen::Vector3d> ground = spread_evenly(scan.ground, options.max_ground_points);
  const std::vector<Eigen::Vector3d> surface = spread_evenly(scan.surface, options.max_surface_points);
  // Level coordinates y = (φx, φy, φz, x, y, z): ground holds roll, pitch and z, planes yaw, x and y.
  constexpr std::array<int, 3> kGroundAxes{0, 1, 5}, kSurfaceAxes{2, 3, 4};
  const auto two_steps = [&](const Problem& p, const RegistrationOptions& o) {
    for (int round = 0; round < o.rounds; ++round) {
      if (!ground.empty()) solve_step(p, FeatureKind::Ground, ground, kGroundAxes, o, res.T_world_scan);
      solve_step(p, FeatureKind::Surface, surface, kSurfaceAxes, o, res.T_world_scan);
    }
  };
  // A prediction far off (after a gap, or the first scans before any velocity is known) leaves few points within
  // the gates: widen them for a first pass, then refine as usual.
  std::vector<Correspondence> initial_matches;
  problem.associate(FeatureKind::Surface, surface, res.T_world_scan, initial_matches);
  if (static_cast<double>(initial_matches.size()) < options.coarse_below * static_cast<double>(surface.size())) {
    RegistrationOptions coarse = options;
    coarse.match.max_neighbour_distance *= options.coarse_scale;
    coarse.max_point_distance *= options.coarse_scale;
    coarse.huber *= options.coarse_scale;
    res.coarse = true;
    two_steps(Problem(map, T_world_map, &world, coarse), coarse);
  }
  two_steps(problem, options);
  problem.associate(FeatureKind::Ground, ground, res.T_world_scan, res.correspondences, /*fit_normal=*/true);
  res.ground_matches = res.correspondences.size();
  problem.associate(FeatureKind::Surface, surface, res.T_world_scan, res.correspondences, /*fit_normal=*/true);
  res.surface_matches = res.correspondences.size() - res.ground_matches;
  double sq = 0;
  for (const auto& c : res.correspondences) sq += std::pow(problem.residual(c, res.T_world_scan, nullptr), 2);
  const std::size_t n = res.correspondences.size();
  res.rms = n ? std::sqrt(sq / static_cast<double>(n)) : 0;
  res.degenerate_directions = analyse_degeneracy(res.correspondences, map, T_world_map, res.T_world_scan, options,
                                                 res.eigenvalues, res.eigenvectors, &res.horizontal_ratio);
  return res;
}

}  // namespace lvio::lidar
