# Fuzz targets for every reader of outside input. With LVIO_FUZZ (a clang build; scripts/fuzz.sh makes one) each
# is a libFuzzer program. Otherwise each is a program that replays its stored inputs, corpus/<target> and
# regressions/<target>, and the suite runs it: CI replays the corpora rather than fuzzing afresh.
add_library(lvio_fuzz_support STATIC fuzz_support.cpp)
target_link_libraries(lvio_fuzz_support PUBLIC lvio::core)

set(_fuzz_links
    "config:lvio_core"
    "kitti_calib:lvio_kitti_raw_reader"
    "kitti_oxts:lvio_kitti_raw_reader"
    "kitti_timestamps:lvio_kitti_raw_reader"
    "kitti_velodyne:lvio_kitti_raw_reader"
    "euroc_csv:lvio_euroc_reader"
    "euroc_sensor_yaml:lvio_euroc_reader"
    "trajectory:lvio_eval"
    "ros_messages:lvio_rosbag_reader")
foreach(entry ${_fuzz_links})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  if(NOT TARGET ${lib})
    message(STATUS "fuzz_${name} is not built: ${lib} is not")
    continue()
  endif()
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE lvio_fuzz_support ${lib})
  if(LVIO_FUZZ)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    target_sources(fuzz_${name} PRIVATE replay_main.cpp)
    set(_inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
      list(APPEND _inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz_replay.${name} COMMAND fuzz_${name} ${_inputs})
    set_tests_properties(fuzz_replay.${name} PROPERTIES TIMEOUT 300)
  endif()
endforeach()
