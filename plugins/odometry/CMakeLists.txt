lvio_add_plugin(NAME odometry SOURCES src/odometry_plugin.cpp)

if(LVIO_BUILD_TESTS)
  add_executable(test_odometry_factor tests/test_relative_pose_factor.cpp)
  target_link_libraries(test_odometry_factor PRIVATE lvio::core GTest::gtest_main)
  gtest_discover_tests(test_odometry_factor)
endif()
