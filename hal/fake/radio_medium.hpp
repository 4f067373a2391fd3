// The simulated radio medium: N robots in one process share the air. A datagram sent by one
// robot reaches each other robot only when the link model gives a signal for that pair; it may
// be lost (probability `loss`) and arrives after a delay (virtual time). Each receiver has a
// fixed-capacity queue; the receiver's radio gets the signal of every datagram, and the
// medium remembers the last signal each robot heard from each other one, which is what the fake
// RSSI source reports (as mac80211's station table would). Deterministic from the seed.
// Storage is sized at construction; send, receive and the RSSI poll never allocate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "common/rng.hpp"
#include "hal/clock.hpp"
#include "hal/fake/link_model.hpp"
#include "hal/radio.hpp"

namespace commap::hal::fake {

struct MediumConfig {
  double loss = 0.0;                       // probability that a datagram to one receiver is lost
  Nanos delay_min = 1 * kNanosPerMilli;    // delivery delay, uniform in [delay_min, delay_max]
  Nanos delay_max = 1 * kNanosPerMilli;
  std::uint64_t seed = 1;
  std::size_t queue_capacity = 64;         // datagrams waiting per receiver
};

struct MediumCounters {
  std::uint64_t transmissions = 0;  // send() calls that went on air
  std::uint64_t queued = 0;         // (datagram, receiver) pairs put in a receive queue
  std::uint64_t no_link = 0;        // pairs the link model said cannot hear each other
  std::uint64_t lost = 0;           // pairs dropped by the loss draw
  std::uint64_t queue_full = 0;     // pairs dropped because the receiver's queue was full
};

// What robot `to` last heard from robot `from`.
struct Heard {
  bool valid = false;
  double signal_dbm = 0.0;
  Nanos at = 0;  // arrival time
};

class RadioMedium {
 public:
  RadioMedium(int robots, const LinkModel& links, const Clock& clock, const MediumConfig& config);
  RadioMedium(const RadioMedium&) = delete;  // the radios point back at their medium
  RadioMedium& operator=(const RadioMedium&) = delete;

  int robots() const { return robots_; }
  Radio& radio(int id) { return radios_[static_cast<std::size_t>(id)]; }
  const MediumCounters& counters() const { return counters_; }
  std::uint64_t queue_full(int receiver) const { return queue_full_[static_cast<std::size_t>(receiver)]; }

  // Marks every datagram for `to` that has arrived by now as heard (updating heard()).
  void settle(int to);
  const Heard& heard(int to, int from) const {
    return heard_[static_cast<std::size_t>(to * robots_ + from)];
  }

 private:
  struct Slot {
    bool used = false;
    bool settled = false;
    int from = -1;
    double signal_dbm = 0.0;
    Nanos arrive_at = 0;
    std::uint64_t order = 0;
    std::size_t size = 0;
    std::uint8_t data[kMaxRadioPayload];
  };

  class FakeRadio final : public Radio {
   public:
    FakeRadio(RadioMedium* m, int id) : medium_(m), id_(id) {}
    int self_id() const override { return id_; }
    SendResult send(std::span<const std::uint8_t> payload) override;
    bool receive(ReceivedDatagram& out) override;
    const RadioCounters& counters() const override { return counters_; }

   private:
    friend class RadioMedium;
    RadioMedium* medium_;
    int id_;
    RadioCounters counters_;
  };

  SendResult transmit(FakeRadio& from, std::span<const std::uint8_t> payload);
  bool deliver(FakeRadio& to, ReceivedDatagram& out);
  Slot* queue_of(int to) { return &slots_[static_cast<std::size_t>(to) * capacity_]; }
  double uniform();  // [0, 1), splitmix64: the same sequence on every platform

  int robots_;
  const LinkModel& links_;
  const Clock& clock_;
  MediumConfig config_;
  std::size_t capacity_;
  SplitMix64 rng_;
  std::uint64_t order_ = 0;
  MediumCounters counters_;
  std::vector<FakeRadio> radios_;
  std::vector<Slot> slots_;
  std::vector<Heard> heard_;
  std::vector<std::uint64_t> queue_full_;
};

}  // namespace commap::hal::fake
