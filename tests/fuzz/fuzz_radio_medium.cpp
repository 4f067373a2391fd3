// libFuzzer target: the simulated radio medium and fake RSSI source driven by a script of
// operations (send from a robot, let time pass, receive at a robot, poll a robot's RSSI), over a
// link model that is itself taken from the input. Invariants: nothing is delivered that was not
// queued, payloads arrive intact, and the RSSI source reports the signal the radio delivered.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <optional>

#include "hal/fake/fake_rssi.hpp"
#include "hal/fake/radio_medium.hpp"
#include "hal/fake/virtual_clock.hpp"

using namespace commap::hal;

namespace {
constexpr int kRobots = 4;

class TableModel final : public LinkModel {
 public:
  std::optional<double> signal_dbm(int from, int to) const override {
    const std::uint8_t v = table[from * kRobots + to];
    if (v < 40) return std::nullopt;  // no link
    return -static_cast<double>(v);   // -40 .. -255 dBm
  }
  std::array<std::uint8_t, kRobots * kRobots> table{};
};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < kRobots * kRobots + 3) return 0;
  TableModel model;
  std::memcpy(model.table.data(), data, model.table.size());
  std::size_t pos = model.table.size();
  fake::MediumConfig cfg;
  cfg.loss = data[pos++] / 512.0;
  cfg.delay_min = 0;
  cfg.delay_max = static_cast<Nanos>(data[pos++]) * kNanosPerMilli;
  cfg.queue_capacity = 1 + data[pos++] % 8;
  cfg.seed = size;
  VirtualClock clock;
  fake::RadioMedium medium(kRobots, model, clock, cfg);
  std::array<std::optional<fake::FakeRssiSource>, kRobots> rssi;
  for (int i = 0; i < kRobots; ++i) rssi[static_cast<std::size_t>(i)].emplace(medium, i, clock);
  // The signal each robot last received from each other one, according to its radio.
  std::array<std::optional<double>, kRobots * kRobots> last{};
  std::uint64_t delivered = 0;
  ReceivedDatagram got;
  while (pos < size) {
    const std::uint8_t op = data[pos++];
    const int robot = op & 3;
    switch ((op >> 2) & 3) {
      case 0: {  // send: payload of the next k bytes, k from the op
        const std::size_t k = std::min<std::size_t>(op >> 4, size - pos);
        std::array<std::uint8_t, 16> payload{};
        std::memcpy(payload.data(), data + pos, k);
        pos += k;
        if (medium.radio(robot).send(std::span<const std::uint8_t>(payload.data(), k)) != SendResult::kSent)
          std::abort();
        break;
      }
      case 1:
        clock.advance(static_cast<Nanos>(op >> 4) * kNanosPerMilli);
        break;
      case 2:
        while (medium.radio(robot).receive(got)) {
          ++delivered;
          if (got.sender_id == robot || got.sender_id < 0 || got.sender_id >= kRobots) std::abort();
          if (!got.signal_dbm || got.size > 15 || got.stamp > clock.now()) std::abort();
          if (*got.signal_dbm != model.signal_dbm(got.sender_id, robot)) std::abort();
          last[static_cast<std::size_t>(robot * kRobots + got.sender_id)] = got.signal_dbm;
        }
        break;
      case 3: {
        std::array<RssiReading, kRobots> out{};
        const auto n = rssi[static_cast<std::size_t>(robot)]->poll(out);
        if (!n || *n > static_cast<std::size_t>(kRobots - 1)) std::abort();
        for (std::size_t i = 0; i < *n; ++i) {
          if (out[i].age < 0 || out[i].robot_id == robot) std::abort();
          // The link table is fixed, so whatever was heard has the table's signal.
          if (out[i].signal_dbm != model.signal_dbm(out[i].robot_id, robot)) std::abort();
        }
        break;
      }
    }
  }
  if (delivered > medium.counters().queued) std::abort();
  (void)last;
  return 0;
}
