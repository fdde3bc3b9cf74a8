# ORB (features2d) and KLT (video) only check that the images suit the visual front end.
find_package(OpenCV 4 REQUIRED COMPONENTS features2d video)
add_executable(fusion_sim_tests
  test_spline_imu.cpp
  test_geodetic_oxts.cpp
  test_lidar.cpp
  test_camera.cpp
  test_output.cpp
  test_route_index.cpp
  test_ground.cpp)
target_link_libraries(fusion_sim_tests PRIVATE lvio_fusion_sim lvio_test_support GTest::gtest_main
                      opencv_features2d opencv_video nlohmann_json::nlohmann_json)
target_compile_definitions(fusion_sim_tests PRIVATE FUSION_SIM_EXE="$<TARGET_FILE:fusion_sim>")
add_dependencies(fusion_sim_tests fusion_sim)
gtest_discover_tests(fusion_sim_tests PROPERTIES TIMEOUT 600)
