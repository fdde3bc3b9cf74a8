#pragma once
// Everything fusion_host leaves in its output folder after a run.
#include <optional>
#include <string>

#include "lvio/host/scheduler.hpp"
#include "lvio/host/system.hpp"

namespace lvio::host {

struct TruthComparison {
  std::size_t matched = 0;
  double rmse_m = 0, max_m = 0;
};

// Position error at matching stamps (within 1 ms), in the shared world frame and without alignment; the full
// ATE/RPE with alignment is fusion_eval's job.
std::optional<TruthComparison> compare_to_truth(const std::vector<StampedPose>& estimate,
                                                const std::vector<StampedPose>& truth);

// `s` with every byte that is not part of a valid UTF-8 sequence written as \xNN.
std::string escape_invalid_utf8(const std::string& s);

// Each file is written whole or not at all (lvio/atomic_file.hpp).
void write_outputs(const std::string& dir, const std::string& config_path, System& system, const RunStats& stats,
                   const std::optional<TruthComparison>& truth);

}  // namespace lvio::host
