#include "lvio/ros1/decode.hpp"

#include <ros/serialization.h>

#include <cstring>

namespace lvio::ros1 {
namespace {

// Walks a serialized message field by field without allocating, failing at the first field that overruns.
class Layout {
 public:
  Layout(const std::vector<std::uint8_t>& bytes, std::string& error)
      : at_(bytes.data()), size_(bytes.size()), left_(bytes.size()), error_(error) {}

  bool fixed(std::size_t n, const char* field) {
    if (n > left_) return fail(field, n);
    left_ -= n;
    return true;
  }
  // A uint32 length followed by that many elements of `element_size` bytes (strings and simple arrays).
  bool sized(std::size_t element_size, const char* field, std::uint32_t* count = nullptr) {
    std::uint32_t n = 0;
    if (!length(field, n)) return false;
    if (count) *count = n;
    const std::uint64_t need = static_cast<std::uint64_t>(n) * element_size;
    if (need > left_) return fail(field, need);
    left_ -= static_cast<std::size_t>(need);
    return true;
  }
  bool length(const char* field, std::uint32_t& n) {
    if (left_ < 4) return fail(field, 4);
    std::memcpy(&n, at_ + (size_ - left_), 4);
    left_ -= 4;
    return true;
  }
  bool header() { return fixed(4 + 8, "header") && sized(1, "header.frame_id"); }
 private:
  bool fail(const char* field, std::uint64_t need) {
    error_ = std::string(field) + ": needs " + std::to_string(need) + " bytes, " + std::to_string(left_) +
             " remain of the message's " + std::to_string(size_);
    return false;
  }
  const std::uint8_t* at_;
  std::size_t size_;
  std::size_t left_;
  std::string& error_;
};

template <class Msg>
bool deserialize(std::vector<std::uint8_t>& bytes, Msg& out, std::string& error) {
  try {
    ros::serialization::IStream in(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
    ros::serialization::deserialize(in, out);
    return true;
  } catch (const std::exception& e) {
    error = e.what();
    return false;
  }
}

}  // namespace

bool decode(std::vector<std::uint8_t>& bytes, sensor_msgs::Image& out, std::string& error) {
  Layout l(bytes, error);
  const bool fits = l.header() && l.fixed(8, "height, width") && l.sized(1, "encoding") &&
                    l.fixed(1 + 4, "is_bigendian, step") && l.sized(1, "data");
  return fits && deserialize(bytes, out, error);
}

bool decode(std::vector<std::uint8_t>& bytes, sensor_msgs::PointCloud2& out, std::string& error) {
  Layout l(bytes, error);
  std::uint32_t fields = 0;
  if (!l.header() || !l.fixed(8, "height, width") || !l.length("fields", fields)) return false;
  for (std::uint32_t i = 0; i < fields; ++i)  // each at least 13 bytes, so the loop ends within the message
    if (!l.sized(1, "fields.name") || !l.fixed(4 + 1 + 4, "fields.offset, datatype, count")) return false;
  const bool fits = l.fixed(1 + 4 + 4, "is_bigendian, point_step, row_step") && l.sized(1, "data") &&
                    l.fixed(1, "is_dense");
  return fits && deserialize(bytes, out, error);
}

bool decode(std::vector<std::uint8_t>& bytes, sensor_msgs::Imu& out, std::string& error) {
  Layout l(bytes, error);
  return l.header() && l.fixed(8 * (4 + 9 + 3 + 9 + 3 + 9), "orientation, rates, accelerations, covariances") &&
         deserialize(bytes, out, error);
}

bool decode(std::vector<std::uint8_t>& bytes, sensor_msgs::NavSatFix& out, std::string& error) {
  Layout l(bytes, error);
  return l.header() && l.fixed(1 + 2, "status") && l.fixed(8 * (3 + 9) + 1, "position, covariance") &&
         deserialize(bytes, out, error);
}

}  // namespace lvio::ros1
