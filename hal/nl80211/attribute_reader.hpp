// Walks a run of netlink attributes with every length bounded by the bytes that remain: a
// length under the 4-byte header or past the end stops the walk and reports where. Types are
// masked with NLA_TYPE_MASK, so the nested flag never hides an attribute.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "hal/nl80211/netlink_bytes.hpp"

namespace commap::hal::nl {

struct Attribute {
  std::uint16_t type = 0;      // masked
  bool nested_flag = false;    // NLA_F_NESTED was set
  std::span<const std::uint8_t> payload;
  std::size_t offset = 0;      // of the attribute header, in the caller's frame of reference
};

class AttributeReader {
 public:
  // base_offset: where bytes[0] sits in the enclosing buffer, so errors name a useful offset.
  AttributeReader(std::span<const std::uint8_t> bytes, std::size_t base_offset)
      : bytes_(bytes), base_(base_offset) {}

  // The next attribute; false at the end or on a bad length (then failed() is true).
  bool next(Attribute& out) {
    if (failed_ || pos_ == bytes_.size()) return false;
    const std::size_t remaining = bytes_.size() - pos_;
    if (remaining < kNlAttrHdrLen) return fail(remaining, remaining);
    const std::uint8_t* p = bytes_.data() + pos_;
    const std::size_t len = load<std::uint16_t>(p);
    if (len < kNlAttrHdrLen || len > remaining) return fail(len, remaining);
    const std::uint16_t raw_type = load<std::uint16_t>(p + 2);
    out.type = static_cast<std::uint16_t>(raw_type & kNlaTypeMask);
    out.nested_flag = (raw_type & kNlaNestedFlag) != 0;
    out.payload = bytes_.subspan(pos_ + kNlAttrHdrLen, len - kNlAttrHdrLen);
    out.offset = base_ + pos_;
    // The last attribute of a run may omit its padding; never step past the end.
    const std::size_t step = align4(len);
    pos_ = step < remaining ? pos_ + step : bytes_.size();
    return true;
  }

  bool failed() const { return failed_; }
  std::size_t error_offset() const { return base_ + pos_; }
  std::size_t error_length() const { return error_len_; }      // the length claimed
  std::size_t error_remaining() const { return error_rem_; }   // the bytes that remained

 private:
  bool fail(std::size_t len, std::size_t remaining) {
    failed_ = true;
    error_len_ = len;
    error_rem_ = remaining;
    return false;
  }

  std::span<const std::uint8_t> bytes_;
  std::size_t base_;
  std::size_t pos_ = 0;
  bool failed_ = false;
  std::size_t error_len_ = 0;
  std::size_t error_rem_ = 0;
};

}  // namespace commap::hal::nl
