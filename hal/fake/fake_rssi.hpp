// The simulator's RSSI source: reports, for one robot, the signal of the last datagram it heard
// from each teammate on the simulated medium, with its age, exactly as the fake radio delivered
// it. Peers silent for longer than the expiry drop out (IBSS station entries expire after 60 s).
#pragma once

#include "hal/fake/radio_medium.hpp"
#include "hal/rssi_source.hpp"

namespace commap::hal::fake {

// The MAC the simulator gives robot `id`: 02:c0:4d:00:hi:lo (locally administered).
MacAddress sim_mac(int id);
// The robot id behind a simulator MAC, or kUnknownRobot.
int sim_robot(const MacAddress& mac);

class FakeRssiSource final : public RssiSource {
 public:
  FakeRssiSource(RadioMedium& medium, int self, const Clock& clock,
                 Nanos expiry = 60 * kNanosPerSecond)
      : medium_(medium), self_(self), clock_(clock), expiry_(expiry) {}

  std::optional<std::size_t> poll(std::span<RssiReading> out) override;
  std::optional<RssiReading> query(const MacAddress& mac) override;

 private:
  std::optional<RssiReading> reading_of(int from, Nanos now) const;

  RadioMedium& medium_;
  int self_;
  const Clock& clock_;
  Nanos expiry_;
};

}  // namespace commap::hal::fake
