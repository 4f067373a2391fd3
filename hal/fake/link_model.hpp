// Which links exist in a simulated world, and how strong they are: the simulated radio medium
// delivers a datagram from one robot to another only when the model gives a signal. The
// simulator adapts the planning signal model (walls, distance, cutoff, noise) to it.
#pragma once

#include <optional>

namespace commap::hal {

class LinkModel {
 public:
  virtual ~LinkModel() = default;
  // Signal in dBm at robot `to` of a frame sent by robot `from` at this moment, or std::nullopt
  // when `to` cannot hear `from`. May be asymmetric. Called once per datagram and receiver.
  virtual std::optional<double> signal_dbm(int from, int to) const = 0;
};

}  // namespace commap::hal
