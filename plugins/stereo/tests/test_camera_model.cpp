// Camera model: distortion against OpenCV's own implementation, undistortion round trips, and triangulation of a
// distorted, unrectified pair along its epipolar geometry.
#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "camera_model.hpp"
#include "klt_tracker.hpp"
#include "stereo_matcher.hpp"

namespace lvio::stereo {
namespace {

// EuRoC cam0 (sensor.yaml) and KITTI raw 2011_09_26 image_00 (calib_cam_to_cam.txt K_00, D_00).
CameraIntrinsics euroc_cam0() {
  CameraIntrinsics k;
  k.width = 752;
  k.height = 480;
  k.fx = 458.654;
  k.fy = 457.296;
  k.cx = 367.215;
  k.cy = 248.375;
  k.distorted = true;
  k.radtan = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
  return k;
}
CameraIntrinsics kitti_raw_cam0() {
  CameraIntrinsics k;
  k.width = 1392;
  k.height = 512;
  k.fx = 984.2439;
  k.fy = 980.8141;
  k.cx = 690.0;
  k.cy = 233.1966;
  k.distorted = true;
  k.radtan = {-0.3728755, 0.2037299, 0.002219027, 0.001383707};
  k.k3 = -0.07233722;
  return k;
}

void expect_matches_opencv_and_round_trips(const CameraIntrinsics& intr) {
  const Camera cam(intr);
  const cv::Matx33d K(intr.fx, 0, intr.cx, 0, intr.fy, intr.cy, 0, 0, 1);
  const std::vector<double> D = {intr.radtan[0], intr.radtan[1], intr.radtan[2], intr.radtan[3], intr.k3};
  double worst_opencv = 0, worst_trip = 0;
  for (int y = 0; y < intr.height; y += 16) {
    for (int x = 0; x < intr.width; x += 16) {
      const Eigen::Vector2d px(x, y);
      const Eigen::Vector2d n = cam.unproject(px);
      worst_trip = std::max(worst_trip, (cam.distort_to_pixel(n) - px).norm());
      std::vector<cv::Point2d> in{{n.x(), n.y()}}, out;  // OpenCV's forward model is the reference
      std::vector<cv::Point3d> obj{{n.x(), n.y(), 1.0}};
      cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, out);
      worst_opencv = std::max(worst_opencv, std::hypot(out[0].x - px.x(), out[0].y - px.y()));
    }
  }
  EXPECT_LT(worst_trip, 1e-6) << "unproject then distort must give the pixel back";
  EXPECT_LT(worst_opencv, 1e-6) << "our distortion must be OpenCV's radtan model";
}

TEST(CameraModel, EurocRadtanMatchesOpenCvAndRoundTrips) { expect_matches_opencv_and_round_trips(euroc_cam0()); }

TEST(CameraModel, StrongKittiRawDistortionRoundTripsToTheCorners) {
  expect_matches_opencv_and_round_trips(kitti_raw_cam0());
}

TEST(CameraModel, RectifiedCameraIsAPlainPinhole) {
  CameraIntrinsics k;
  k.width = 1242;
  k.height = 375;
  k.fx = k.fy = 721.5377;
  k.cx = 609.5593;
  k.cy = 172.854;
  const Camera cam(k);
  const Eigen::Vector3d P(2.0, -1.0, 10.0);
  const auto px = cam.project(P);
  ASSERT_TRUE(px);
  EXPECT_NEAR(px->x(), k.fx * 0.2 + k.cx, 1e-9);
  EXPECT_NEAR(px->y(), k.fy * -0.1 + k.cy, 1e-9);
  EXPECT_TRUE(cam.unproject(*px).isApprox(Eigen::Vector2d(0.2, -0.1), 1e-12));
  EXPECT_FALSE(cam.project({0, 0, -1}));
}

TEST(StereoMatcher, TriangulatesADistortedUnrectifiedPairAlongItsEpipolarGeometry) {
  ChannelCalibration c;
  c.cameras = {euroc_cam0(), euroc_cam0()};
  c.cameras[1].fx = 457.587;
  c.cameras[1].cx = 379.999;
  c.cameras[1].radtan = {-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05};
  // EuRoC's right camera: 11 cm to the right, turned by a few milliradians.
  c.T_left_right.linear() = Eigen::AngleAxisd(0.0025, Eigen::Vector3d(0.3, 1, -0.2).normalized()).toRotationMatrix();
  c.T_left_right.translation() = Eigen::Vector3d(0.110074, -0.000156, 0.000889);
  const StereoRig rig = StereoRig::from(c);
  const KltTracker klt;
  const StereoMatcher matcher(rig, klt);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-0.6, 0.6), uy(-0.4, 0.4), ud(1.0, 5.0);
  const Eigen::Isometry3d T_rl = rig.T_left_right.inverse();
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d P = Eigen::Vector3d(ux(rng), uy(rng), 1.0) * ud(rng);
    const auto pl = rig.left.project(P), pr = rig.right.project(T_rl * P);
    ASSERT_TRUE(pl && pr);
    // What the matcher sees: distorted pixels, unprojected with each camera's own model.
    const auto depth = matcher.triangulate(rig.left.unproject(*pl), rig.right.unproject(*pr));
    ASSERT_TRUE(depth);
    EXPECT_NEAR(*depth, P.z(), 1e-6 * P.z());
    // Two pixels off the epipolar line (vertically, the line is nearly horizontal) is not a match.
    EXPECT_FALSE(matcher.triangulate(rig.left.unproject(*pl), rig.right.unproject(*pr + Eigen::Vector2d(0, 2))));
  }
  EXPECT_THROW(StereoRig::from(ChannelCalibration{}), std::invalid_argument);
}

}  // namespace
}  // namespace lvio::stereo
