// What a node knows of one teammate, from its authenticated datagrams: when it was last heard
// (at all, its state, showing it hears us), its last state message, and the relay bookkeeping of
// which readings it holds. Kept by the node's comms; read by the missions through TeamLink.
#pragma once

#include <array>
#include <cstdint>

#include "firmware/mission/config.hpp"
#include "firmware/readings/reading_log.hpp"
#include "firmware/wire/messages.hpp"
#include "hal/clock.hpp"

namespace commap::firmware {

struct Peer {
  bool known = false;           // in the team
  hal::MacAddress mac{};
  Role role = Role::kSolo;
  hal::Nanos last_heard = -1;   // any authenticated datagram
  hal::Nanos last_state = -1;   // its last state message
  // Its last datagram that shows it hears us: a reply to our poll, an ack of our directive.
  hal::Nanos last_heard_us = -1;
  wire::StateMsg state;         // the last one
  bool summary_known = false;
  std::array<std::uint32_t, ReadingLog::kMaxTakers> holds_below{};  // its summary (and what we sent since)
  hal::Nanos summary_at = -1;  // when its last summary came
  // What we last broadcast it of each taker: a summary older than that send does not know it.
  std::array<std::uint32_t, ReadingLog::kMaxTakers> sent_below{};
  std::array<hal::Nanos, ReadingLog::kMaxTakers> sent_at{};
};

}  // namespace commap::firmware
