// Builds netlink messages into a caller-owned buffer: message header, generic-netlink header,
// attributes (with nesting and the 64-bit PAD rule). Used for the requests the reader sends and
// by the fakes that build canned kernel replies. Never allocates; a buffer that is too small
// makes ok() false instead of overrunning.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/nl80211/netlink_bytes.hpp"

namespace commap::hal::nl {

class NetlinkWriter {
 public:
  explicit NetlinkWriter(std::span<std::uint8_t> buf) : buf_(buf) {}

  // Starts a message; end_message() writes its final length.
  void begin_message(std::uint16_t type, std::uint16_t flags, std::uint32_t seq,
                     std::uint32_t portid = 0);
  void genl_header(std::uint8_t cmd, std::uint8_t version = 1);
  void end_message();

  void put_u8(std::uint16_t type, std::uint8_t v) { put_bytes(type, &v, 1); }
  void put_u16(std::uint16_t type, std::uint16_t v);
  void put_u32(std::uint16_t type, std::uint32_t v);
  // A u64 attribute as the kernel's nla_put_u64_64bit writes it: a PAD attribute first when
  // the value would otherwise not be 8-byte aligned.
  void put_u64(std::uint16_t type, std::uint64_t v, std::uint16_t pad_type);
  void put_bytes(std::uint16_t type, const void* data, std::size_t n);
  void put_string(std::uint16_t type, const char* s);  // with its NUL

  // Nesting: begin_nest returns a token for end_nest, which writes the nest's length. The
  // NLA_F_NESTED flag is set on the type when `flag` is true (newer kernels do this).
  std::size_t begin_nest(std::uint16_t type, bool flag = true);
  void end_nest(std::size_t token);

  // Raw bytes, for building deliberately broken messages in tests.
  void put_raw(const void* data, std::size_t n);

  bool ok() const { return ok_; }
  std::size_t size() const { return pos_; }
  std::span<const std::uint8_t> bytes() const { return {buf_.data(), pos_}; }

 private:
  std::uint8_t* reserve(std::size_t n);  // nullptr (and ok_ = false) when it does not fit
  void pad_to_4();

  std::span<std::uint8_t> buf_;
  std::size_t pos_ = 0;
  std::size_t msg_start_ = 0;
  bool in_message_ = false;
  bool ok_ = true;
};

}  // namespace commap::hal::nl
