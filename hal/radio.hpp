// The radio interface: fixed-size datagrams to and from the team, non-blocking, with counters.
// Implemented by UDP broadcast/multicast (hal/linux/udp_radio.hpp) and the simulated medium
// (hal/fake/radio_medium.hpp). The firmware's wire protocol travels in the payload.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "hal/clock.hpp"

namespace commap::hal {

// Largest payload a datagram carries. With the 8-byte radio header (hal/radio_frame.hpp) a
// datagram stays well under one 1500-byte Ethernet/WiFi MTU, so it is never fragmented.
inline constexpr std::size_t kMaxRadioPayload = 1200;

struct RadioCounters {
  std::uint64_t sent = 0;         // datagrams handed to the medium
  std::uint64_t received = 0;     // datagrams delivered to the caller
  std::uint64_t too_large = 0;    // send() refused: payload over kMaxRadioPayload
  std::uint64_t truncated = 0;    // received datagrams longer than a radio frame (dropped)
  std::uint64_t malformed = 0;    // received datagrams that are not radio frames (dropped)
  std::uint64_t own = 0;          // our own broadcasts looped back to us (dropped)
  std::uint64_t errors = 0;       // socket errors on send or receive
  std::uint64_t would_block = 0;  // send() found the socket buffer or medium queue full
  // Datagrams the kernel dropped because the socket's receive queue was full (SO_RXQ_OVFL):
  // the loop read too slowly or a flood filled it. The simulated medium's full queue is here too.
  std::uint64_t queue_full = 0;
};

struct ReceivedDatagram {
  int sender_id = -1;                      // robot id from the radio header
  std::optional<double> signal_dbm;        // signal of this datagram when the medium knows it
  Nanos stamp = 0;                         // clock time it was received
  std::size_t size = 0;                    // payload bytes in data
  std::array<std::uint8_t, kMaxRadioPayload> data{};
  std::span<const std::uint8_t> payload() const { return {data.data(), size}; }
};

enum class SendResult { kSent, kTooLarge, kWouldBlock, kError };

class Radio {
 public:
  virtual ~Radio() = default;
  // This robot's id, written into every datagram it sends.
  virtual int self_id() const = 0;
  // Sends one datagram to every teammate in range. Never blocks, never allocates.
  virtual SendResult send(std::span<const std::uint8_t> payload) = 0;
  // Takes the next received datagram into out; false when none is waiting. Never blocks.
  virtual bool receive(ReceivedDatagram& out) = 0;
  virtual const RadioCounters& counters() const = 0;
};

}  // namespace commap::hal
