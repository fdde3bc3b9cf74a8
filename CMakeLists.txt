cmake_minimum_required(VERSION 3.22)
project(LvioFusion VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LVIO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(LVIO_BUILD_BENCHMARKS "Build the Google Benchmark programs in bench/" ON)
set(LVIO_SANITIZE "" CACHE STRING "Sanitizers to build with: address,undefined or thread")
option(LVIO_WERROR "Treat warnings as errors" OFF)
option(LVIO_FUZZ "Build tests/fuzz as libFuzzer targets (clang; see scripts/fuzz.sh)" OFF)

include(GNUInstallDirs)
# Everything lands in one folder so fusion_host finds the in-tree plugins without installing.
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(LVIO_PLUGIN_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/lvio_fusion/plugins)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

add_compile_options(-Wall -Wextra)
if(LVIO_WERROR)
  add_compile_options(-Werror)
endif()
# A sanitized build runs several times slower, so its end-to-end tests get longer timeouts.
set(LVIO_TIMEOUT_SCALE 1)
if(LVIO_SANITIZE)
  add_compile_options(-fsanitize=${LVIO_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${LVIO_SANITIZE})
  set(LVIO_TIMEOUT_SCALE 6)
endif()
if(LVIO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LVIO_FUZZ needs clang++ (CMAKE_CXX_COMPILER=clang++); scripts/fuzz.sh sets it")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage for libFuzzer in everything the targets link
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs imgproc)

include(cmake/LvioPlugin.cmake)
function(lvio_install_plugin target)
  install(TARGETS ${target} LIBRARY DESTINATION ${LVIO_PLUGIN_INSTALL_DIR})
endfunction()

if(LVIO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # Test-only helpers shared by every folder's tests (where the recorded data is, ...).
  add_library(lvio_test_support INTERFACE)
  target_include_directories(lvio_test_support INTERFACE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(lvio_test_support INTERFACE LVIO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(lvio_test_support INTERFACE GTest::gtest)
endif()

add_subdirectory(core)
add_subdirectory(sensors)
add_subdirectory(plugins)
add_subdirectory(examples/position_prior)
add_subdirectory(tools)
if(LVIO_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(LVIO_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(LVIO_BUILD_TESTS OR LVIO_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/LvioFusionConfig.cmake.in
  ${CMAKE_BINARY_DIR}/LvioFusionConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/LvioFusion)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/LvioFusionConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/LvioFusionConfig.cmake ${CMAKE_BINARY_DIR}/LvioFusionConfigVersion.cmake
  cmake/LvioPlugin.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/LvioFusion)
install(EXPORT LvioFusionTargets NAMESPACE lvio:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/LvioFusion)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/lvio_fusion/configs)
