// KITTI raw timestamps.txt: every line is a stamp or an error naming the file and line, never both.
#include "fuzz_support.hpp"
#include "lvio/kitti_raw/timestamps.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto& dir = lvio::fuzz::ScratchDir::get();
  const std::string path = dir.write("timestamps.txt", std::string(reinterpret_cast<const char*>(data), size));
  LVIO_FUZZ_EXPECT_NAMED({path}, {
    const lvio::kitti_raw::StampFile f = lvio::kitti_raw::read_stamp_file(path);
    std::size_t missing = 0;
    for (const auto& s : f.stamps) missing += s ? 0 : 1;
    LVIO_FUZZ_CHECK(missing == f.errors.size());
    for (const std::string& e : f.errors) LVIO_FUZZ_CHECK(e.rfind(path + ":", 0) == 0);
  });
  return 0;
}
