// Fake RSSI: the medium's "last heard" table seen as a station dump.
#include "hal/fake/fake_rssi.hpp"

namespace commap::hal::fake {

MacAddress sim_mac(int id) {
  return {0x02, 0xc0, 0x4d, 0x00, static_cast<std::uint8_t>((id >> 8) & 0xff),
          static_cast<std::uint8_t>(id & 0xff)};
}

int sim_robot(const MacAddress& m) {
  if (m[0] != 0x02 || m[1] != 0xc0 || m[2] != 0x4d || m[3] != 0x00) return kUnknownRobot;
  return static_cast<int>(m[4]) << 8 | m[5];
}

std::optional<RssiReading> FakeRssiSource::reading_of(int from, Nanos now) const {
  if (from == self_ || from < 0 || from >= medium_.robots()) return std::nullopt;
  const Heard& h = medium_.heard(self_, from);
  if (!h.valid || now - h.at > expiry_) return std::nullopt;
  RssiReading r;
  r.mac = sim_mac(from);
  r.robot_id = from;
  r.signal_dbm = h.signal_dbm;
  r.age = now - h.at;
  r.stamp = now;
  return r;
}

std::optional<std::size_t> FakeRssiSource::poll(std::span<RssiReading> out) {
  medium_.settle(self_);
  const Nanos now = clock_.now();
  std::size_t n = 0;
  for (int from = 0; from < medium_.robots() && n < out.size(); ++from)
    if (const auto r = reading_of(from, now)) out[n++] = *r;
  return n;
}

std::optional<RssiReading> FakeRssiSource::query(const MacAddress& mac) {
  medium_.settle(self_);
  return reading_of(sim_robot(mac), clock_.now());
}

}  // namespace commap::hal::fake
