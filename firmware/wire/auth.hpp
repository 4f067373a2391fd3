// Authentication of the team's datagrams: HMAC-SHA256 (libsodium) with the team key over every
// byte before the tag, and replay protection by a per-sender sequence window. Fixed memory;
// nothing here allocates after the key is loaded.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "common/capacities.hpp"
#include "common/result.hpp"

namespace commap::firmware::wire {

inline constexpr std::size_t kKeyBytes = 32;
inline constexpr std::size_t kTagBytes = 32;
using Tag = std::array<std::uint8_t, kTagBytes>;

class TeamKey {
 public:
  // The 32 key bytes. Calls sodium_init() (idempotent): construct at initialisation.
  explicit TeamKey(std::span<const std::uint8_t, kKeyBytes> key);
  // A key file: exactly 64 hexadecimal digits (whitespace around them allowed), or exactly 32
  // raw bytes that are not all hexadecimal digits and whitespace (those are a hex key cut short).
  // Refuses anything else with the file and what is wrong.
  static Result<TeamKey> from_file(const std::string& path);
  // Parses the hexadecimal form (for tests and configs).
  static Result<TeamKey> from_hex(std::string_view hex);

  Tag sign(std::span<const std::uint8_t> message) const;
  // Constant-time comparison of the tag of `message` with `tag`.
  bool verify(std::span<const std::uint8_t> message, std::span<const std::uint8_t, kTagBytes> tag) const;

 private:
  std::array<std::uint8_t, kKeyBytes> key_{};
};

// Accepts each (sender, sequence) at most once. A sequence far behind the newest of its sender
// (more than kWindow back) is refused as a replay too, so the window is bounded. Robot ids are
// 0..kMaxSenders-1. Sequences are 64-bit and a sender starts them at its start time in
// microseconds, so a robot that restarts continues above what it sent before and is not taken
// for a replay.
class ReplayWindow {
 public:
  static constexpr int kMaxSenders = static_cast<int>(capacity::kRobotIds);
  static constexpr std::uint64_t kWindow = 64;

  enum class Verdict { kFresh, kReplayed, kTooOld, kBadSender };
  // Checks without recording (a datagram is recorded only after it authenticated).
  Verdict check(int sender, std::uint64_t seq) const;
  // Records an authenticated datagram's sequence.
  void accept(int sender, std::uint64_t seq);

 private:
  struct Sender {
    bool seen = false;
    std::uint64_t newest = 0;
    std::uint64_t bits = 0;  // bit i: newest - i was accepted
  };
  std::array<Sender, kMaxSenders> senders_{};
};

}  // namespace commap::firmware::wire
