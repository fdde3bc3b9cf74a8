# Scan → features (deskew, range image, ground, curvature, voxel grid). Included by CMakeLists.txt after
# find_package(PCL); a static library so the plugin module, the tests and the benchmark link the same code.
add_library(lvio_lidar_features STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/src/range_image.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/deskew.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/ground_segmentation.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/curvature.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/surface_features.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/voxel_downsample.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/scan_features.cpp)
target_include_directories(lvio_lidar_features PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# PCL's headers are the library's own business (SYSTEM: their warnings are not ours under -Werror).
target_include_directories(lvio_lidar_features SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
# PCL_NO_PRECOMPILE: the VoxelGrid and SAC templates are compiled here rather than taken from libpcl, so a point
# cloud's storage is allocated and freed by the same code. Otherwise ASan builds break: Eigen's aligned_allocator
# switches to its handmade alignment under __SANITIZE_ADDRESS__, libpcl (not instrumented) allocates with plain
# malloc, and freeing libpcl's buffer here is a heap-buffer-overflow.
target_compile_definitions(lvio_lidar_features PRIVATE ${PCL_DEFINITIONS} PCL_NO_PRECOMPILE)
# GCC 12 at -O3 flags Eigen's 3×3 eigensolver inside PCL's plane refit as maybe-uninitialized (the covariance is
# filled before use); a known false positive of inlined Eigen code, which SYSTEM does not silence.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/ground_segmentation.cpp PROPERTIES
                            COMPILE_OPTIONS -Wno-maybe-uninitialized)
target_link_libraries(lvio_lidar_features PUBLIC lvio::core PRIVATE ${PCL_LIBRARIES})
# Linked into the plugin MODULE: position independent, and nothing exported from it.
set_target_properties(lvio_lidar_features PROPERTIES CXX_VISIBILITY_PRESET hidden POSITION_INDEPENDENT_CODE ON)

if(LVIO_BUILD_TESTS)
  add_executable(test_lidar_features
    ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_curvature.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_scan_features.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_scan_features_kitti.cpp)
  target_include_directories(test_lidar_features PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_link_libraries(test_lidar_features PRIVATE lvio_lidar_features lvio_kitti_raw_reader lvio_test_support
                        GTest::gtest_main)
  gtest_discover_tests(test_lidar_features PROPERTIES TIMEOUT 120)
endif()

if(LVIO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_lidar_features ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_lidar_features.cpp)
  target_link_libraries(bench_lidar_features PRIVATE lvio_lidar_features lvio_kitti_raw_reader benchmark::benchmark)
  target_include_directories(bench_lidar_features PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_compile_definitions(bench_lidar_features PRIVATE LVIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
