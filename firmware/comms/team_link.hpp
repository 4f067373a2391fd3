// The team as a mission sees it: send a message, ask whether a teammate is in touch, read what
// it last said, poll now. The node's comms implement it; a mission's tests fake it.
#pragma once

#include "firmware/comms/peer.hpp"
#include "firmware/wire/messages.hpp"
#include "hal/clock.hpp"

namespace commap::firmware {

class TeamLink {
 public:
  // Signs and broadcasts one message; false if it was not sent (counted by the comms).
  virtual bool send(const wire::Body& body) = 0;
  // Heard within the last 2.5 s (states come at 1 Hz).
  virtual bool connected(int peer, hal::Nanos t) const = 0;
  // Connected, and it has shown it hears us within the last two polls: a directive needs both
  // ways (it out, its ack back), and a link near the cutoff can work one way only.
  virtual bool two_way(int peer, hal::Nanos t) const = 0;
  // Connected, and it answered us (a reply to a poll, or an ack) within the last 2.5 s: it hears
  // us now, not only at its last periodic poll (up to 21 s ago with six robots).
  virtual bool hears_us_now(int peer, hal::Nanos t) const = 0;
  // A poll to `peer` alone, never a reading (poll id 0): its reply shows it hears us. At most one
  // a second; its cost is a datagram each way.
  virtual void probe(int peer, hal::Nanos t) = 0;
  // What this robot knows of teammate `id` (0..63; an id outside the team reads as never heard).
  virtual const Peer& peer(int id) const = 0;
  // A poll now, outside the periodic ones (the graph strategy measures a configuration so).
  virtual void poll_now(hal::Nanos t) = 0;

 protected:
  ~TeamLink() = default;
};

}  // namespace commap::firmware
