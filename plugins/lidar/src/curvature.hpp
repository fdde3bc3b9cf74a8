#pragma once
// The paper's curvature on a window in memory, without building a vector per return.
namespace lvio::lidar {

// `r` points to the 2n+1 ranges r_{i−n} … r_{i+n}; n ≥ 1. NaN when r_i is not positive.
double paper_curvature(const double* r, int n, double a);

}  // namespace lvio::lidar
