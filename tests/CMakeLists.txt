# Faulty plugins live in their own folder so they never shadow real ones.
set(LVIO_TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/test_plugins)
set(_faults wrong_abi throws_on_configure misnamed no_entry null_factory throws_on_describe frames_only)
set(_i 1)
set(_fault_targets "")
foreach(name ${_faults})
  list(APPEND _fault_targets lvio_${name})
  add_library(lvio_${name} MODULE plugins/faulty_plugins.cpp)
  target_compile_definitions(lvio_${name} PRIVATE FAULT=${_i})
  target_link_libraries(lvio_${name} PRIVATE lvio::core)
  set_target_properties(lvio_${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${LVIO_TEST_PLUGIN_DIR}
                                                CXX_VISIBILITY_PRESET hidden)
  math(EXPR _i "${_i} + 1")
endforeach()
# A synthetic loop closure, for the test that a global correction moves the window (vio_run.sh global_follow).
add_library(lvio_loop_jolt MODULE plugins/loop_jolt.cpp)
target_link_libraries(lvio_loop_jolt PRIVATE lvio::core)
set_target_properties(lvio_loop_jolt PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${LVIO_TEST_PLUGIN_DIR}
                                              CXX_VISIBILITY_PRESET hidden)
file(WRITE ${LVIO_TEST_PLUGIN_DIR}/liblvio_corrupt.so "this is not an ELF file\n")

add_executable(lvio_core_tests
  test_config.cpp
  test_factor_graph.cpp
  test_batched_cost.cpp
  test_plugin_loader.cpp
  test_scheduler.cpp
  test_transactions.cpp
  test_param_table.cpp
  test_pose_history.cpp
  test_world_directions.cpp
  test_stream_monitor.cpp
  test_system.cpp
  test_trajectory_io.cpp
  test_trajectory_recorder.cpp
  test_so3.cpp
  test_diagnostics.cpp
  test_fusion_host.cpp)
target_include_directories(lvio_core_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)  # core-internal classes
target_link_libraries(lvio_core_tests PRIVATE lvio::core lvio::synthetic_messages lvio_test_support GTest::gtest_main
                      nlohmann_json::nlohmann_json)
target_compile_definitions(lvio_core_tests PRIVATE
  LVIO_TEST_PLUGIN_DIR="${LVIO_TEST_PLUGIN_DIR}"
  LVIO_PLUGIN_DIR="${CMAKE_LIBRARY_OUTPUT_DIRECTORY}"
  LVIO_FUSION_HOST="$<TARGET_FILE:fusion_host>")
add_dependencies(lvio_core_tests lvio_synthetic lvio_odometry lvio_position_prior fusion_host ${_fault_targets})
gtest_discover_tests(lvio_core_tests PROPERTIES TIMEOUT 120)

# The sources' headers compile without the factor graph and Ceres.
add_executable(lvio_source_api_tests test_source_api.cpp)
target_link_libraries(lvio_source_api_tests PRIVATE lvio_euroc_reader lvio_kitti_odometry_reader lvio_kitti_raw_reader
                      GTest::gtest_main)
gtest_discover_tests(lvio_source_api_tests PROPERTIES TIMEOUT 60)

# Schur-complement marginalization, on Ceres and Eigen alone.
add_executable(lvio_marginalization_tests test_marginalization.cpp)
target_link_libraries(lvio_marginalization_tests PRIVATE lvio::core lvio_test_support GTest::gtest_main)
gtest_discover_tests(lvio_marginalization_tests PROPERTIES TIMEOUT 120)

add_executable(lvio_pose_graph_tests test_pose_graph.cpp test_pose_graph_factors.cpp test_pose_graph_transactions.cpp)
target_include_directories(lvio_pose_graph_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)  # robust_loss.hpp
target_link_libraries(lvio_pose_graph_tests PRIVATE lvio::core lvio_test_support GTest::gtest_main)
gtest_discover_tests(lvio_pose_graph_tests PROPERTIES TIMEOUT 120)

# An out-of-tree plugin built against the installed package and run through the installed fusion_host.
add_test(NAME out_of_tree_plugin
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/out_of_tree)
set_tests_properties(out_of_tree_plugin PROPERTIES TIMEOUT 600)

# Every plugin's README parameter table says what the plugin declares (names, defaults, units).
add_test(NAME readme_params
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/integration/check_readme_params.py
                 ${CMAKE_RUNTIME_OUTPUT_DIRECTORY} ${PROJECT_SOURCE_DIR})

# The demo's pipeline (fusion_sim -> kitti_raw -> fusion_host -> fusion_eval) on a short simulated drive.
add_test(NAME sim_pipeline
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/sim_pipeline.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/sim_pipeline)
math(EXPR _timeout "600 * ${LVIO_TIMEOUT_SCALE}")
set_tests_properties(sim_pipeline PROPERTIES TIMEOUT ${_timeout})

# Odometry end to end (issues 4 and 5): configs/*.yaml on simulated and real data, scored by fusion_eval.
foreach(case sim_k00 sim_faults sim_camera_drop sim_texture_poor fault_matrix kitti_raw_0013 kitti_odometry_0013 euroc lidar_sim_k00 lidar_sim_faults
        lidar_kitti_raw_0013 global_follow)
  set(name vio_${case})
  if(case MATCHES "^lidar_")
    set(name ${case})
  endif()
  add_test(NAME ${name}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/integration/vio_run.sh ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/vio ${case})
  math(EXPR _timeout "900 * ${LVIO_TIMEOUT_SCALE}")
  set_tests_properties(${name} PROPERTIES TIMEOUT ${_timeout} SKIP_RETURN_CODE 77)
endforeach()
set_tests_properties(vio_global_follow PROPERTIES ENVIRONMENT LVIO_PLUGIN_PATH=${LVIO_TEST_PLUGIN_DIR})
# The lidar runs are compared with the stereo+IMU runs of the same data.
set_tests_properties(vio_sim_k00 PROPERTIES FIXTURES_SETUP k00_stereo_imu)
set_tests_properties(vio_kitti_raw_0013 PROPERTIES FIXTURES_SETUP drive0013_stereo_imu)
set_tests_properties(lidar_sim_k00 PROPERTIES FIXTURES_REQUIRED k00_stereo_imu)
set_tests_properties(lidar_kitti_raw_0013 PROPERTIES FIXTURES_REQUIRED drive0013_stereo_imu)
