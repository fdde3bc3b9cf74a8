list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)

lvio_add_plugin(NAME gps SOURCES src/gps_plugin.cpp src/spike_filter.cpp src/fix_screening.cpp)
target_include_directories(lvio_gps SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(lvio_gps PRIVATE ${GeographicLib_LIBRARIES})

if(LVIO_BUILD_TESTS)
  add_executable(test_gps tests/test_gps_position_factor.cpp tests/test_gps_fusion.cpp tests/test_spike_filter.cpp
                          tests/test_fix_screening.cpp src/spike_filter.cpp src/fix_screening.cpp)
  target_include_directories(test_gps PRIVATE src)
  target_include_directories(test_gps SYSTEM PRIVATE ${GeographicLib_INCLUDE_DIRS})
  target_link_libraries(test_gps PRIVATE lvio::core ${GeographicLib_LIBRARIES} GTest::gtest_main)
  target_compile_definitions(test_gps PRIVATE LVIO_PLUGIN_DIR="${CMAKE_LIBRARY_OUTPUT_DIRECTORY}")
  add_dependencies(test_gps lvio_gps lvio_motion_model)
  gtest_discover_tests(test_gps)
endif()
