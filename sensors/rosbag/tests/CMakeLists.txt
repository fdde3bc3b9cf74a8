add_executable(lvio_rosbag_tests
  test_conversions.cpp
  test_ordering.cpp
  test_calibration.cpp
  test_rosbag_source.cpp
  test_rosbag_errors.cpp
  test_decode.cpp)
target_link_libraries(lvio_rosbag_tests PRIVATE lvio_rosbag_reader lvio_test_support GTest::gtest_main)
target_compile_definitions(lvio_rosbag_tests PRIVATE LVIO_PLUGIN_DIR="${CMAKE_LIBRARY_OUTPUT_DIRECTORY}")
add_dependencies(lvio_rosbag_tests lvio_rosbag)
gtest_discover_tests(lvio_rosbag_tests PROPERTIES TIMEOUT 120)
