// NetlinkWriter: bounded writes of netlink headers and attributes.
#include "hal/nl80211/netlink_writer.hpp"

#include <cstring>

namespace commap::hal::nl {

std::uint8_t* NetlinkWriter::reserve(std::size_t n) {
  if (!ok_ || n > buf_.size() - pos_) {
    ok_ = false;
    return nullptr;
  }
  std::uint8_t* p = buf_.data() + pos_;
  pos_ += n;
  return p;
}

void NetlinkWriter::pad_to_4() {
  const std::size_t pad = align4(pos_) - pos_;
  if (std::uint8_t* p = reserve(pad)) std::memset(p, 0, pad);
}

void NetlinkWriter::begin_message(std::uint16_t type, std::uint16_t flags, std::uint32_t seq,
                                  std::uint32_t portid) {
  msg_start_ = pos_;
  in_message_ = true;
  std::uint8_t* p = reserve(kNlMsgHdrLen);
  if (!p) return;
  store<std::uint32_t>(p, 0);
  store<std::uint16_t>(p + 4, type);
  store<std::uint16_t>(p + 6, flags);
  store<std::uint32_t>(p + 8, seq);
  store<std::uint32_t>(p + 12, portid);
}

void NetlinkWriter::genl_header(std::uint8_t cmd, std::uint8_t version) {
  std::uint8_t* p = reserve(kGenlHdrLen);
  if (!p) return;
  p[0] = cmd;
  p[1] = version;
  p[2] = 0;
  p[3] = 0;
}

void NetlinkWriter::end_message() {
  pad_to_4();
  if (!ok_ || !in_message_) return;
  store<std::uint32_t>(buf_.data() + msg_start_, static_cast<std::uint32_t>(pos_ - msg_start_));
  in_message_ = false;
}

void NetlinkWriter::put_bytes(std::uint16_t type, const void* data, std::size_t n) {
  if (n > 0xffff - kNlAttrHdrLen) {
    ok_ = false;
    return;
  }
  std::uint8_t* p = reserve(kNlAttrHdrLen + n);
  if (!p) return;
  store<std::uint16_t>(p, static_cast<std::uint16_t>(kNlAttrHdrLen + n));
  store<std::uint16_t>(p + 2, type);
  if (n > 0) std::memcpy(p + kNlAttrHdrLen, data, n);
  pad_to_4();
}

void NetlinkWriter::put_u16(std::uint16_t type, std::uint16_t v) { put_bytes(type, &v, sizeof v); }
void NetlinkWriter::put_u32(std::uint16_t type, std::uint32_t v) { put_bytes(type, &v, sizeof v); }

void NetlinkWriter::put_u64(std::uint16_t type, std::uint64_t v, std::uint16_t pad_type) {
  // The value starts 4 bytes after the attribute header; pad so that it is 8-byte aligned
  // relative to the buffer start, as nla_put_u64_64bit does relative to the skb.
  if ((pos_ + kNlAttrHdrLen) % 8 != 0) put_bytes(pad_type, nullptr, 0);
  put_bytes(type, &v, sizeof v);
}

void NetlinkWriter::put_string(std::uint16_t type, const char* s) {
  put_bytes(type, s, std::strlen(s) + 1);
}

std::size_t NetlinkWriter::begin_nest(std::uint16_t type, bool flag) {
  const std::size_t token = pos_;
  std::uint8_t* p = reserve(kNlAttrHdrLen);
  if (!p) return token;
  store<std::uint16_t>(p, 0);
  store<std::uint16_t>(p + 2, static_cast<std::uint16_t>(flag ? (type | kNlaNestedFlag) : type));
  return token;
}

void NetlinkWriter::end_nest(std::size_t token) {
  if (!ok_) return;
  const std::size_t len = pos_ - token;
  if (len > 0xffff) {
    ok_ = false;
    return;
  }
  store<std::uint16_t>(buf_.data() + token, static_cast<std::uint16_t>(len));
}

void NetlinkWriter::put_raw(const void* data, std::size_t n) {
  if (std::uint8_t* p = reserve(n)) std::memcpy(p, data, n);
}

}  // namespace commap::hal::nl
