# Stereo visual odometry. The frontend and the factor are a static library so the tests and the benchmark link
# them; the module only adds the entry point.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc video features2d calib3d)

add_library(lvio_stereo_frontend STATIC
  src/camera_model.cpp
  src/reprojection_factor.cpp
  src/depth_prior_factor.cpp
  src/lidar_depth.cpp
  src/klt_tracker.cpp
  src/feature_extractor.cpp
  src/stereo_matcher.cpp
  src/disparity_refiner.cpp
  src/pose_verifier.cpp
  src/feature_grid.cpp
  src/stereo_odometry.cpp
  src/keyframe.cpp
  src/relocalization.cpp
  src/window.cpp
  src/landmark_depths.cpp
  src/stereo_plugin.cpp)
target_include_directories(lvio_stereo_frontend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lvio_stereo_frontend PUBLIC lvio::core opencv_core opencv_imgproc opencv_video
                      opencv_features2d opencv_calib3d)
set_target_properties(lvio_stereo_frontend PROPERTIES CXX_VISIBILITY_PRESET hidden)

lvio_add_plugin(NAME stereo SOURCES src/plugin_entry.cpp)
target_link_libraries(lvio_stereo PRIVATE lvio_stereo_frontend)

if(LVIO_BUILD_TESTS)
  add_executable(test_stereo
    tests/test_reprojection_factor.cpp
    tests/test_lidar_depth.cpp
    tests/test_camera_model.cpp
    tests/test_feature_grid.cpp
    tests/test_euroc_moving.cpp
    tests/test_kitti_drive13.cpp
    tests/test_tracking_loss.cpp
    tests/test_sim_disparity.cpp)
  target_include_directories(test_stereo PRIVATE tests)
  # test_sim_disparity.cpp simulates its drive.
  target_compile_definitions(test_stereo PRIVATE FUSION_SIM_EXE="$<TARGET_FILE:fusion_sim>")
  add_dependencies(test_stereo fusion_sim)
  target_link_libraries(test_stereo PRIVATE lvio_stereo_frontend lvio_euroc_reader lvio_kitti_raw_reader
                        lvio_test_support GTest::gtest_main)
  gtest_discover_tests(test_stereo PROPERTIES TIMEOUT 300)
endif()

if(LVIO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_stereo bench/bench_stereo.cpp)
  target_link_libraries(bench_stereo PRIVATE lvio_stereo_frontend lvio_kitti_raw_reader benchmark::benchmark)
  target_compile_definitions(bench_stereo PRIVATE LVIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
