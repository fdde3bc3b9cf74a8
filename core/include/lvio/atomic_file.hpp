#pragma once
// An output file written whole or not at all: into `path` + ".partial" beside it, renamed onto `path` by commit().
// A reader never sees half a file, and an earlier run's file stays in place until the new one is complete. Every
// failure names the file and says why ("No space left on device").
#include <cstdio>
#include <string>
#include <string_view>

namespace lvio {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);  // throws std::runtime_error
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();                      // without commit(), the partial file is removed
  void write(std::string_view text);  // throws std::runtime_error
  void commit();                      // throws std::runtime_error
  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void fail(const char* what, int error);
  std::string path_, partial_;
  std::FILE* f_ = nullptr;
};

}  // namespace lvio
