#include "fuzz_support.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace lvio::fuzz {

ScratchDir& ScratchDir::get() {
  static ScratchDir dir;
  return dir;
}

ScratchDir::ScratchDir() {
  const char* tmp = std::getenv("TMPDIR");
  path_ = (fs::path(tmp && *tmp ? tmp : "/tmp") / ("lvio_fuzz_" + std::to_string(::getpid()))).string();
  fs::create_directories(path_);
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

std::string ScratchDir::write(const std::string& name, const std::string& bytes) const {
  const std::string file = (fs::path(path_) / name).string();
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz harness: cannot write %s\n", file.c_str());
    std::abort();
  }
  return file;
}

std::vector<std::string> split_input(const std::uint8_t* data, std::size_t size, std::size_t parts) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  static const std::string kCut = "\n@@@@\n";
  std::vector<std::string> out;
  std::size_t from = 0;
  while (out.size() + 1 < parts) {
    const std::size_t at = text.find(kCut, from);
    if (at == std::string::npos) break;
    out.push_back(text.substr(from, at - from + 1));  // the piece keeps its final newline
    from = at + kCut.size();
  }
  out.push_back(text.substr(from));
  out.resize(parts);
  return out;
}

void expect_error_naming(const std::exception& e, const std::vector<std::string>& names) {
  const std::string what = e.what();
  if (dynamic_cast<const std::runtime_error*>(&e))
    for (const std::string& n : names)
      if (!n.empty() && what.find(n) != std::string::npos) return;
  std::fprintf(stderr, "fuzz finding: an error that is not a runtime_error naming its file: %s\n", what.c_str());
  std::abort();
}

bool is_rigid(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  return T.matrix().allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         R.determinant() > 0;
}

bool is_usable(const CameraIntrinsics& k) {
  return k.width > 0 && k.height > 0 && k.fx > 0 && k.fy > 0 && std::isfinite(k.fx) && std::isfinite(k.fy) &&
         std::isfinite(k.cx) && std::isfinite(k.cy);
}

void fail(const char* property, const char* file, int line) {
  std::fprintf(stderr, "fuzz finding: %s:%d: %s does not hold\n", file, line, property);
  std::abort();
}

}  // namespace lvio::fuzz
