// Canned kernel replies for the nl80211 reader: builders that lay out CTRL_CMD_NEWFAMILY,
// NL80211_CMD_NEW_STATION, NLMSG_DONE and NLMSG_ERROR exactly as the kernel does (nested flag,
// PAD before 64-bit values), and a transport that serves queued chunks as recv() would.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "hal/nl80211/netlink_transport.hpp"
#include "hal/nl80211/netlink_writer.hpp"
#include "hal/rssi_source.hpp"

namespace commap::hal::fake {

struct CannedStation {
  MacAddress mac{};
  std::uint32_t ifindex = 3;
  std::uint32_t generation = 7;
  std::optional<std::uint32_t> inactive_ms = 120;
  std::optional<std::uint32_t> rx_bytes = 1000;   // RX_BYTES (u32)
  std::optional<std::uint32_t> tx_bytes = 2000;
  std::optional<std::uint64_t> rx_bytes64;        // RX_BYTES64 (u64, after a PAD)
  std::optional<std::uint64_t> tx_bytes64;
  std::optional<std::int8_t> signal = -60;
  std::optional<std::int8_t> signal_avg;
  std::optional<std::uint32_t> rx_packets = 10;
  std::optional<std::uint32_t> tx_packets = 20;
  std::optional<std::uint32_t> tx_retries = 1;
  std::optional<std::uint32_t> tx_failed = 0;
  bool chain_signal = true;       // CHAIN_SIGNAL nest (ignored by the parser, must be skipped)
  bool nested_flag = true;        // NLA_F_NESTED on STA_INFO
  bool unknown_attributes = false;  // an attribute id no kernel uses, at both levels
};

void write_station(nl::NetlinkWriter& w, std::uint16_t family, std::uint32_t seq,
                   const CannedStation& s, bool multi = true);
void write_done(nl::NetlinkWriter& w, std::uint32_t seq);
void write_error(nl::NetlinkWriter& w, std::uint32_t seq, int errno_value);
// A CTRL_CMD_NEWFAMILY reply as the kernel sends it for "nl80211" (name, id, version,
// header size, max attribute, one op).
void write_family_reply(nl::NetlinkWriter& w, std::uint32_t seq, std::uint16_t family_id);

// The three stations of the committed captures (tests/hal/data/): a strong peer with 64-bit
// byte counters, a weak one without SIGNAL_AVG, and one reporting 0 dBm (no reading) with
// attributes no parser knows.
std::vector<CannedStation> reference_stations();
// A recorded session as recv() returned it: the family reply, then one station dump whose
// stations are split over two datagrams, the second ending with NLMSG_DONE.
std::vector<std::vector<std::uint8_t>> reference_session(std::uint16_t family_id);

class CannedTransport final : public nl::NetlinkTransport {
 public:
  // echo_seq: rewrite the sequence number of every served message to that of the last request,
  // as the kernel's replies carry it.
  explicit CannedTransport(bool echo_seq = true) : echo_seq_(echo_seq) {}

  void queue(std::span<const std::uint8_t> chunk);  // allocates: call before a tripwire
  std::size_t pending() const { return chunks_.size() - next_; }

  int send(std::span<const std::uint8_t> request) override;
  nl::RecvResult recv(std::span<std::uint8_t> buf, Nanos timeout) override;

  std::size_t requests() const { return requests_; }
  std::span<const std::uint8_t> last_request() const { return {last_request_, last_len_}; }
  void fail_sends_with(int err) { send_error_ = err; }

 private:
  std::vector<std::vector<std::uint8_t>> chunks_;
  std::size_t next_ = 0;
  bool echo_seq_;
  std::size_t requests_ = 0;
  std::uint32_t last_seq_ = 0;
  std::uint8_t last_request_[128]{};
  std::size_t last_len_ = 0;
  int send_error_ = 0;
};

}  // namespace commap::hal::fake
