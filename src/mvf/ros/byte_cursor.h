// Bounds-checked little-endian reads over a byte span, for the record layouts of bag containers
// (MCAP, ROS 1 bags). Every read past the end throws std::runtime_error "CONTEXT: PROBLEM".
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>

namespace mvf {

class ByteCursor {
 public:
  ByteCursor(std::span<const std::uint8_t> bytes, std::string context) : bytes_(bytes), context_(std::move(context)) {}

  [[noreturn]] void Fail(const std::string& problem) const { throw std::runtime_error(context_ + ": " + problem); }

  template <class T>
  T Read(const char* what) {
    const std::span<const std::uint8_t> raw = Take(sizeof(T), what);
    T value;
    std::memcpy(&value, raw.data(), sizeof(T));  // the host is little endian (x86, arm64)
    return value;
  }
  std::span<const std::uint8_t> Take(std::uint64_t count, const char* what) {
    if (count > remaining()) {
      Fail(std::string(what) + ": needs " + std::to_string(count) + " bytes at byte " + std::to_string(position_) +
           ", only " + std::to_string(remaining()) + " are left (truncated?)");
    }
    const std::span<const std::uint8_t> taken = bytes_.subspan(position_, static_cast<std::size_t>(count));
    position_ += static_cast<std::size_t>(count);
    return taken;
  }
  // A string with a uint32 length prefix (MCAP).
  std::string_view PrefixedString(const char* what) {
    const std::span<const std::uint8_t> raw = Take(Read<std::uint32_t>(what), what);
    return {reinterpret_cast<const char*>(raw.data()), raw.size()};
  }

  std::size_t position() const { return position_; }
  std::size_t remaining() const { return bytes_.size() - position_; }
  bool done() const { return position_ >= bytes_.size(); }
  const std::string& context() const { return context_; }

 private:
  std::span<const std::uint8_t> bytes_;
  std::string context_;
  std::size_t position_ = 0;
};

}  // namespace mvf
