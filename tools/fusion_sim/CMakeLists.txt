# fusion_sim: a multi-sensor KITTI-raw-layout simulator (stereo, HDL-64 lidar, 100 Hz OXTS/IMU, GPS).
add_library(lvio_fusion_sim STATIC
  spline.cpp
  trajectory.cpp
  rig.cpp
  geodetic.cpp
  texture.cpp
  texture_library.cpp
  scene.cpp
  ground.cpp
  town.cpp
  route_index.cpp
  renderer.cpp
  camera.cpp
  lidar.cpp
  imu.cpp
  gps.cpp
  oxts.cpp
  kitti_writer.cpp
  options.cpp
  simulator.cpp)
target_include_directories(lvio_fusion_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# --trajectory kittiNN looks here unless --data-dir or $LVIO_DATA_DIR says otherwise.
set_source_files_properties(simulator.cpp PROPERTIES COMPILE_DEFINITIONS
  LVIO_SIM_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
target_link_libraries(lvio_fusion_sim PUBLIC lvio::core lvio_kitti_raw_reader Eigen3::Eigen Threads::Threads
                      opencv_core opencv_imgproc opencv_imgcodecs PRIVATE nlohmann_json::nlohmann_json)

add_executable(fusion_sim main.cpp)
target_link_libraries(fusion_sim PRIVATE lvio_fusion_sim)
install(TARGETS fusion_sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(LVIO_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
  add_subdirectory(tests)
endif()
