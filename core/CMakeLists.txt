add_library(lvio_core SHARED
  src/config.cpp
  src/diagnostics.cpp
  src/factor_graph.cpp
  src/factor_graph_apply.cpp
  src/factor_graph_gather.cpp
  src/factor_graph_index.cpp
  src/marginalization.cpp
  src/factor_graph_solve.cpp
  src/window_departures.cpp
  src/window_marginalization.cpp
  src/global_optimizer.cpp
  src/inline_executor.cpp
  src/measurement.cpp
  src/pacing.cpp
  src/params.cpp
  src/plugin_loader.cpp
  src/plugin_slot.cpp
  src/pose_history.cpp
  src/pose_graph.cpp
  src/pose_graph_apply.cpp
  src/relative_pose_factor.cpp
  src/robust_loss.cpp
  src/batched_cost.cpp
  src/scheduler.cpp
  src/solve_trigger.cpp
  src/stream_merger.cpp
  src/stream_monitor.cpp
  src/system.cpp
  src/threaded_executor.cpp
  src/trajectory_io.cpp
  src/atomic_file.cpp
  src/trajectory_recorder.cpp
  src/frame_gaps.cpp
  src/transaction.cpp)
add_library(lvio::core ALIAS lvio_core)
set_target_properties(lvio_core PROPERTIES OUTPUT_NAME lvio_core EXPORT_NAME core)
target_include_directories(lvio_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lvio_core
  PUBLIC Eigen3::Eigen Ceres::ceres Threads::Threads
  PRIVATE yaml-cpp spdlog::spdlog fmt::fmt ${CMAKE_DL_LIBS})
install(TARGETS lvio_core EXPORT LvioFusionTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
