# ROS1 bag source. Debian 12's rosbag has no pkg-config file that resolves (rosbag_storage.pc requires a
# pluginlib.pc that does not exist), so the headers and libraries are found one by one. rosbag/bag.h includes <pluginlib/class_loader.hpp>, which Debian installs under
# /usr/include/pluginlib/pluginlib/..., and that in turn needs the class_loader, rcpputils, rcutils and
# ament_index_cpp folders on the include path.
set(_lvio_rosbag_debs
    "librosbag-dev libsensor-msgs-dev pluginlib-dev libclass-loader-dev librcpputils-dev librcutils-dev libament-index-cpp-dev")

set(_lvio_rosbag_headers
    rosbag/bag.h:rosbag sensor_msgs/PointCloud2.h:sensor_msgs std_msgs/String.h:std_msgs
    ros/serialization.h:roscpp_serialization console_bridge/console.h:console_bridge
    pluginlib/class_loader.hpp:pluginlib class_loader/class_loader.hpp:class_loader
    rcpputils/shared_library.hpp:rcpputils rcutils/logging_macros.h:rcutils
    ament_index_cpp/get_package_prefix.hpp:ament_index_cpp)
set(_lvio_rosbag_missing "")
set(_lvio_rosbag_includes "")
foreach(entry ${_lvio_rosbag_headers})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 header)
  list(GET parts 1 name)
  # Plain /usr/include first, then the per-package folder Debian uses for the ROS 2 helper libraries.
  find_path(LVIO_ROSBAG_INC_${name} NAMES ${header} PATH_SUFFIXES ${name})
  if(LVIO_ROSBAG_INC_${name})
    list(APPEND _lvio_rosbag_includes ${LVIO_ROSBAG_INC_${name}})
  else()
    list(APPEND _lvio_rosbag_missing ${header})
  endif()
endforeach()

set(_lvio_rosbag_libs "")
foreach(lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge)
  find_library(LVIO_ROSBAG_LIB_${lib} NAMES ${lib})
  if(LVIO_ROSBAG_LIB_${lib})
    list(APPEND _lvio_rosbag_libs ${LVIO_ROSBAG_LIB_${lib}})
  else()
    list(APPEND _lvio_rosbag_missing lib${lib}.so)
  endif()
endforeach()

if(_lvio_rosbag_missing)
  list(JOIN _lvio_rosbag_missing ", " _lvio_missing_text)
  message(WARNING "sensors/rosbag is NOT built: missing ${_lvio_missing_text}. "
                  "Install the Debian packages ${_lvio_rosbag_debs} (scripts/install-deps.sh does) and re-run cmake.")
  return()
endif()
list(REMOVE_DUPLICATES _lvio_rosbag_includes)
message(STATUS "sensors/rosbag: ROS1 bag source enabled (${LVIO_ROSBAG_LIB_rosbag_storage})")

# The reading logic, static so that the tests link it directly.
add_library(lvio_rosbag_reader STATIC
  src/bag_facts.cpp
  src/bag_stream.cpp
  src/calibration_params.cpp
  src/cloud_conversion.cpp
  src/image_conversion.cpp
  src/decode.cpp
  src/imu_gnss_conversion.cpp
  src/settings.cpp
  src/stamp_order.cpp
  src/stereo_pairer.cpp)
target_include_directories(lvio_rosbag_reader PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# SYSTEM: the ROS headers are not ours to keep warning-free.
target_include_directories(lvio_rosbag_reader SYSTEM PUBLIC ${_lvio_rosbag_includes})
target_link_libraries(lvio_rosbag_reader PUBLIC lvio::core lvio::sensor_common ${_lvio_rosbag_libs}
                      PRIVATE opencv_core opencv_imgproc)
set_target_properties(lvio_rosbag_reader PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)

lvio_add_plugin(NAME rosbag SOURCES src/rosbag_source.cpp)
target_link_libraries(lvio_rosbag PRIVATE lvio_rosbag_reader)
# The static libraries' symbols stay inside the module: only lvio_plugin_entry is exported.
target_link_options(lvio_rosbag PRIVATE "LINKER:--exclude-libs,ALL")

if(LVIO_BUILD_TESTS)
  add_subdirectory(tests)
endif()
