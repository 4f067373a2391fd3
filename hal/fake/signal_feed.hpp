// The signal feed of a simulated world for robots that run as separate processes (the
// two-process test, a simulator driving real `commap` binaries): the world sends each robot, over
// UDP, the signal it receives from each peer; SignalFeedSource serves it as the RSSI source, as
// the nl80211 reader serves the card's station table. Datagram, little-endian:
//   offset  size  field
//        0     4  magic "CMSG"
//        4     1  version (1)
//        5     1  count n (1..16)
//        6  10 n  n x {MAC (6 bytes), signal dBm (f32)}
//   6+10n      4  CRC-32 of the bytes before it (common/crc32.hpp)
// A datagram replaces what was known of the peers it names; a peer not named for longer than
// the expiry is no longer heard.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <utility>

#include "common/result.hpp"
#include "hal/linux/datagram_socket.hpp"
#include "hal/rssi_source.hpp"

namespace commap::hal::fake {

inline constexpr std::size_t kMaxFeedPeers = 16;
inline constexpr std::size_t kMaxFeedBytes = 6 + 10 * kMaxFeedPeers + 4;

struct FeedEntry {
  MacAddress mac{};
  double signal_dbm = 0.0;
};

struct SignalFeed {
  std::size_t count = 0;
  std::array<FeedEntry, kMaxFeedPeers> entries{};
};

enum class FeedError { kNone, kWrongSize, kBadMagic, kBadVersion, kBadCount, kBadChecksum, kImpossible };
const char* describe(FeedError e);

// Returns the datagram's size, 0 when the feed has no entry, too many, or a signal outside
// -120..0 dBm or not finite.
std::size_t encode_signal_feed(const SignalFeed& feed, std::span<std::uint8_t, kMaxFeedBytes> out);
FeedError decode_signal_feed(std::span<const std::uint8_t> bytes, SignalFeed& out);

struct FeedCounters {
  std::uint64_t accepted = 0;
  std::uint64_t rejected = 0;       // any FeedError
  std::uint64_t oversize = 0;
  std::uint64_t socket_errors = 0;
  std::uint64_t queue_full = 0;     // dropped by the kernel for a full receive queue (SO_RXQ_OVFL)
  std::uint64_t table_full = 0;     // entries for a 17th peer and beyond: not kept
};

class SignalFeedSource final : public RssiSource {
 public:
  // Binds 127.0.0.1:port (0: any free port; bound_port() tells which).
  static Result<std::unique_ptr<SignalFeedSource>> open(std::uint16_t port, const Clock& clock,
                                                        Nanos expiry = 2 * kNanosPerSecond);
  SignalFeedSource(const SignalFeedSource&) = delete;
  SignalFeedSource& operator=(const SignalFeedSource&) = delete;

  std::optional<std::size_t> poll(std::span<RssiReading> out) override;
  std::optional<RssiReading> query(const MacAddress& mac) override;
  std::uint16_t bound_port() const { return socket_.bound_port(); }
  const FeedCounters& counters() const { return counters_; }
  RssiSourceDrops drops() const override;

 private:
  SignalFeedSource(DatagramSocket socket, const Clock& clock, Nanos expiry)
      : socket_(std::move(socket)), clock_(clock), expiry_(expiry) {}
  void drain();
  struct Peer {
    bool used = false;
    MacAddress mac{};
    double signal_dbm = 0.0;
    Nanos at = 0;
  };
  void take(const SignalFeed& feed);
  DatagramSocket socket_;
  const Clock& clock_;
  Nanos expiry_;
  std::array<Peer, kMaxFeedPeers> peers_{};
  std::array<std::uint8_t, kMaxFeedBytes> buf_{};
  FeedCounters counters_;
};

}  // namespace commap::hal::fake
