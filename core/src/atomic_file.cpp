#include "lvio/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace lvio {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), partial_(path_ + ".partial") {
  f_ = std::fopen(partial_.c_str(), "w");
  if (!f_) fail("cannot open for writing", errno);
}

AtomicFile::~AtomicFile() {
  if (f_) std::fclose(f_);
  if (!partial_.empty()) std::remove(partial_.c_str());
}

void AtomicFile::fail(const char* what, int error) {
  throw std::runtime_error(path_ + ": " + what + ": " + std::strerror(error));
}

void AtomicFile::write(std::string_view text) {
  if (!f_) throw std::logic_error(path_ + ": written after commit");
  if (std::fwrite(text.data(), 1, text.size(), f_) != text.size()) fail("write failed", errno);
}

void AtomicFile::commit() {
  if (!f_) throw std::logic_error(path_ + ": committed twice");
  // Buffered data reaches the file system here: a full disk shows at the flush or the close, not at fwrite.
  if (std::fflush(f_) != 0) fail("write failed", errno);
  std::FILE* f = f_;
  f_ = nullptr;
  if (std::fclose(f) != 0) fail("write failed", errno);
  if (std::rename(partial_.c_str(), path_.c_str()) != 0) fail("cannot replace", errno);
  partial_.clear();
}

}  // namespace lvio
