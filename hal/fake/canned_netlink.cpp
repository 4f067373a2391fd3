// Canned nl80211 replies laid out like the kernel's (net/wireless/nl80211.c nl80211_send_station).
#include "hal/fake/canned_netlink.hpp"

#include <linux/genetlink.h>
#include <linux/netlink.h>
#include <linux/nl80211.h>

#include <algorithm>
#include <cstring>

namespace commap::hal::fake {

namespace {
constexpr std::uint16_t kUnknownAttr = 0x3ffe;  // fits NLA_TYPE_MASK, no kernel uses it
}

void write_station(nl::NetlinkWriter& w, std::uint16_t family, std::uint32_t seq,
                   const CannedStation& s, bool multi) {
  w.begin_message(family, static_cast<std::uint16_t>(multi ? NLM_F_MULTI : 0), seq);
  w.genl_header(NL80211_CMD_NEW_STATION, 1);
  w.put_u32(NL80211_ATTR_IFINDEX, s.ifindex);
  w.put_bytes(NL80211_ATTR_MAC, s.mac.data(), s.mac.size());
  w.put_u32(NL80211_ATTR_GENERATION, s.generation);
  if (s.unknown_attributes) w.put_u32(kUnknownAttr, 0xdeadbeef);
  const std::size_t nest = w.begin_nest(NL80211_ATTR_STA_INFO, s.nested_flag);
  if (s.inactive_ms) w.put_u32(NL80211_STA_INFO_INACTIVE_TIME, *s.inactive_ms);
  if (s.rx_bytes) w.put_u32(NL80211_STA_INFO_RX_BYTES, *s.rx_bytes);
  if (s.tx_bytes) w.put_u32(NL80211_STA_INFO_TX_BYTES, *s.tx_bytes);
  if (s.rx_bytes64) w.put_u64(NL80211_STA_INFO_RX_BYTES64, *s.rx_bytes64, NL80211_STA_INFO_PAD);
  if (s.tx_bytes64) w.put_u64(NL80211_STA_INFO_TX_BYTES64, *s.tx_bytes64, NL80211_STA_INFO_PAD);
  if (s.signal) w.put_u8(NL80211_STA_INFO_SIGNAL, static_cast<std::uint8_t>(*s.signal));
  if (s.signal_avg) w.put_u8(NL80211_STA_INFO_SIGNAL_AVG, static_cast<std::uint8_t>(*s.signal_avg));
  if (s.chain_signal && s.signal) {
    const std::size_t chain = w.begin_nest(NL80211_STA_INFO_CHAIN_SIGNAL, s.nested_flag);
    w.put_u8(0, static_cast<std::uint8_t>(*s.signal - 1));
    w.put_u8(1, static_cast<std::uint8_t>(*s.signal - 3));
    w.end_nest(chain);
  }
  if (s.rx_packets) w.put_u32(NL80211_STA_INFO_RX_PACKETS, *s.rx_packets);
  if (s.tx_packets) w.put_u32(NL80211_STA_INFO_TX_PACKETS, *s.tx_packets);
  if (s.tx_retries) w.put_u32(NL80211_STA_INFO_TX_RETRIES, *s.tx_retries);
  if (s.tx_failed) w.put_u32(NL80211_STA_INFO_TX_FAILED, *s.tx_failed);
  if (s.unknown_attributes) w.put_u32(kUnknownAttr, 42);
  w.end_nest(nest);
  w.end_message();
}

void write_done(nl::NetlinkWriter& w, std::uint32_t seq) {
  w.begin_message(NLMSG_DONE, NLM_F_MULTI, seq);
  const std::int32_t zero = 0;
  w.put_raw(&zero, sizeof zero);
  w.end_message();
}

void write_error(nl::NetlinkWriter& w, std::uint32_t seq, int errno_value) {
  w.begin_message(NLMSG_ERROR, 0, seq);
  const std::int32_t err = -errno_value;
  w.put_raw(&err, sizeof err);
  // The kernel echoes the header of the request it refuses.
  std::uint8_t echoed[16]{};
  nl::store<std::uint32_t>(echoed, 20);
  nl::store<std::uint32_t>(echoed + 8, seq);
  w.put_raw(echoed, sizeof echoed);
  w.end_message();
}

void write_family_reply(nl::NetlinkWriter& w, std::uint32_t seq, std::uint16_t family_id) {
  w.begin_message(GENL_ID_CTRL, 0, seq);
  w.genl_header(CTRL_CMD_NEWFAMILY, 2);
  w.put_string(CTRL_ATTR_FAMILY_NAME, NL80211_GENL_NAME);
  w.put_u16(CTRL_ATTR_FAMILY_ID, family_id);
  w.put_u32(CTRL_ATTR_VERSION, 1);
  w.put_u32(CTRL_ATTR_HDRSIZE, 0);
  w.put_u32(CTRL_ATTR_MAXATTR, NL80211_ATTR_MAX);
  const std::size_t ops = w.begin_nest(CTRL_ATTR_OPS);
  const std::size_t op = w.begin_nest(1);
  w.put_u32(CTRL_ATTR_OP_ID, NL80211_CMD_GET_STATION);
  w.put_u32(CTRL_ATTR_OP_FLAGS, 0x0e);
  w.end_nest(op);
  w.end_nest(ops);
  w.end_message();
}

std::vector<CannedStation> reference_stations() {
  std::vector<CannedStation> v(3);
  v[0].mac = {0x02, 0x00, 0x00, 0x00, 0x00, 0x01};
  v[0].signal = -48;
  v[0].signal_avg = -50;
  v[0].inactive_ms = 40;
  v[0].rx_bytes64 = 5'000'000'000ULL;  // over 32 bits: only RX_BYTES64 carries it
  v[0].rx_bytes = 705'032'704u;        // what the u32 counter shows (wrapped)
  v[0].tx_bytes64 = 123'456;
  v[0].rx_packets = 1520;
  v[0].tx_packets = 1490;
  v[0].tx_retries = 12;
  v[0].tx_failed = 1;
  v[1].mac = {0x02, 0x00, 0x00, 0x00, 0x00, 0x02};
  v[1].signal = -71;
  v[1].inactive_ms = 880;
  v[1].nested_flag = false;  // older kernels do not set NLA_F_NESTED
  v[2].mac = {0x02, 0x00, 0x00, 0x00, 0x00, 0x03};
  v[2].signal = 0;
  v[2].signal_avg = 0;
  v[2].inactive_ms = 59'000;
  v[2].unknown_attributes = true;
  return v;
}

std::vector<std::vector<std::uint8_t>> reference_session(std::uint16_t family_id) {
  std::vector<std::vector<std::uint8_t>> chunks;
  std::vector<std::uint8_t> buf(8192);
  const auto take = [&](nl::NetlinkWriter& w) {
    chunks.emplace_back(w.bytes().begin(), w.bytes().end());
  };
  {
    nl::NetlinkWriter w(buf);
    write_family_reply(w, 1, family_id);
    take(w);
  }
  const std::vector<CannedStation> st = reference_stations();
  {
    nl::NetlinkWriter w(buf);
    write_station(w, family_id, 2, st[0]);
    write_station(w, family_id, 2, st[1]);
    take(w);
  }
  {
    nl::NetlinkWriter w(buf);
    write_station(w, family_id, 2, st[2]);
    write_done(w, 2);
    take(w);
  }
  return chunks;
}

void CannedTransport::queue(std::span<const std::uint8_t> chunk) {
  chunks_.emplace_back(chunk.begin(), chunk.end());
}

int CannedTransport::send(std::span<const std::uint8_t> request) {
  ++requests_;
  last_len_ = std::min(request.size(), sizeof last_request_);
  std::memcpy(last_request_, request.data(), last_len_);
  if (request.size() >= nl::kNlMsgHdrLen) last_seq_ = nl::load<std::uint32_t>(request.data() + 8);
  return send_error_;
}

nl::RecvResult CannedTransport::recv(std::span<std::uint8_t> buf, Nanos /*timeout*/) {
  nl::RecvResult r;
  if (next_ == chunks_.size()) return r;  // nothing more: as if the budget ran out
  const std::vector<std::uint8_t>& c = chunks_[next_++];
  const std::size_t n = std::min(c.size(), buf.size());
  std::memcpy(buf.data(), c.data(), n);
  if (echo_seq_) {
    // Walk whole messages only; a deliberately broken chunk is served as it is.
    std::size_t pos = 0;
    while (pos + nl::kNlMsgHdrLen <= n) {
      const std::uint32_t len = nl::load<std::uint32_t>(buf.data() + pos);
      if (len < nl::kNlMsgHdrLen || len > n - pos) break;
      nl::store<std::uint32_t>(buf.data() + pos + 8, last_seq_);
      pos += nl::align4(len);
    }
  }
  r.status = c.size() > buf.size() ? nl::RecvResult::Status::kTruncated
                                   : nl::RecvResult::Status::kData;
  r.size = n;
  return r;
}

}  // namespace commap::hal::fake
