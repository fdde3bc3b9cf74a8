# The preintegration math and the initializer are a static library, so the tests and the benchmark link exactly
# the code the plugin runs.
add_library(lvio_imu_math STATIC
  src/imu_samples.cpp
  src/initializer.cpp
  src/pose_predictor.cpp
  src/preintegration.cpp
  src/imu_preintegration_factor.cpp)
target_include_directories(lvio_imu_math PUBLIC src)
target_link_libraries(lvio_imu_math PUBLIC lvio::core)
set_target_properties(lvio_imu_math PROPERTIES CXX_VISIBILITY_PRESET hidden)

lvio_add_plugin(NAME imu SOURCES src/imu_plugin.cpp)
target_link_libraries(lvio_imu PRIVATE lvio_imu_math)

if(LVIO_BUILD_TESTS)
  add_executable(test_imu
    tests/test_covariance.cpp
    tests/test_euroc_preintegration.cpp
    tests/test_factor_jacobians.cpp
    tests/test_imu_plugin.cpp
    tests/test_initializer.cpp
    tests/test_pose_predictor.cpp)
  target_link_libraries(test_imu PRIVATE lvio_imu_math lvio::euroc_reader lvio_test_support GTest::gtest_main)
  target_compile_definitions(test_imu PRIVATE LVIO_PLUGIN_DIR="${CMAKE_LIBRARY_OUTPUT_DIRECTORY}")
  add_dependencies(test_imu lvio_imu)
  gtest_discover_tests(test_imu PROPERTIES TIMEOUT 120)
endif()

if(LVIO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_imu bench/bench_imu.cpp)
  target_link_libraries(bench_imu PRIVATE lvio_imu_math benchmark::benchmark_main)
endif()
