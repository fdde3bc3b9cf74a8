# Lidar: the paper's plane features and point-to-plane factors against a local map of the last lidar keyframes.
# PCL stays inside this folder. Without VTK: with --no-install-recommends its config fails on MPI.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search filters sample_consensus segmentation)

# Scan → features (deskew, range image, ground, curvature, voxel grid): lvio_lidar_features, its test and benchmark.
include(${CMAKE_CURRENT_SOURCE_DIR}/features.cmake)

# Registration, the local map, the factor, the odometry and the plugin class: a static library so the tests link
# what the plugin runs; the module only adds the entry point.
add_library(lvio_lidar_odometry STATIC
  src/point_to_plane_factor.cpp
  src/local_map.cpp
  src/scan_registration.cpp
  src/lidar_odometry.cpp
  src/lidar_plugin.cpp)
target_include_directories(lvio_lidar_odometry PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lvio_lidar_odometry PUBLIC lvio_lidar_features lvio::core ${PCL_LIBRARIES})
target_include_directories(lvio_lidar_odometry SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
# As in features.cmake: the k-d tree templates compiled here, so ASan builds free what they allocated.
target_compile_definitions(lvio_lidar_odometry PRIVATE ${PCL_DEFINITIONS} PCL_NO_PRECOMPILE)
set_target_properties(lvio_lidar_odometry PROPERTIES CXX_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)

lvio_add_plugin(NAME lidar SOURCES src/plugin_entry.cpp)
target_link_libraries(lvio_lidar PRIVATE lvio_lidar_odometry)

if(LVIO_BUILD_TESTS)
  add_executable(test_lidar
    tests/test_point_to_plane_factor.cpp
    tests/test_registration.cpp
    tests/test_lidar_plugin.cpp)
  target_include_directories(test_lidar PRIVATE tests)
  target_link_libraries(test_lidar PRIVATE lvio_lidar_odometry lvio_kitti_raw_reader lvio_test_support GTest::gtest_main)
  gtest_discover_tests(test_lidar PROPERTIES TIMEOUT 300)
endif()

if(LVIO_BUILD_BENCHMARKS)
  add_executable(bench_lidar_registration bench/bench_lidar_registration.cpp)
  target_include_directories(bench_lidar_registration PRIVATE tests)
  target_link_libraries(bench_lidar_registration PRIVATE lvio_lidar_odometry lvio_kitti_raw_reader benchmark::benchmark)
  target_compile_definitions(bench_lidar_registration PRIVATE LVIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
