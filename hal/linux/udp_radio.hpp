// The real radio: UDP datagrams on the robots' ad-hoc interface, to a broadcast address, a
// multicast group or one unicast address. Non-blocking both ways; every outcome is counted.
// Our own broadcasts come back to us (broadcast and multicast loop) and are dropped by sender id.
#pragma once

#include <netinet/in.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "common/result.hpp"
#include "hal/clock.hpp"
#include "hal/linux/datagram_socket.hpp"
#include "hal/radio.hpp"
#include "hal/radio_frame.hpp"

namespace commap::hal {

struct UdpRadioConfig {
  int self_id = 0;
  // Local address and port to bind. Broadcast needs 0.0.0.0 (datagrams to x.y.z.255 are not
  // addressed to the interface's own address); multicast binds the group address so that only
  // the team's traffic arrives; port 0 takes any free port (tests, unicast).
  std::string bind_address = "0.0.0.0";
  std::uint16_t port = 47700;
  // Where send() goes: broadcast (e.g. 10.42.0.255), multicast group (224.0.0.0/4) or unicast.
  std::string destination = "255.255.255.255";
  std::uint16_t destination_port = 47700;
  // Multicast only: local IPv4 address of the interface to send from and join on.
  std::string multicast_interface;
  // Optional SO_BINDTODEVICE (the ad-hoc interface, e.g. wlan0; needs CAP_NET_RAW).
  std::string device;
  int receive_buffer_bytes = 256 * 1024;
};

class UdpRadio final : public Radio {
 public:
  // Opens and configures the socket, or an Error naming the setting that failed.
  static Result<std::unique_ptr<UdpRadio>> open(const UdpRadioConfig& config, const Clock& clock);
  UdpRadio(const UdpRadio&) = delete;
  UdpRadio& operator=(const UdpRadio&) = delete;

  int self_id() const override { return self_id_; }
  SendResult send(std::span<const std::uint8_t> payload) override;
  bool receive(ReceivedDatagram& out) override;
  const RadioCounters& counters() const override { return counters_; }

  // The port actually bound (useful with port 0).
  std::uint16_t bound_port() const { return socket_.bound_port(); }
  // Changes where send() goes (numeric IPv4); false on a bad address.
  bool set_destination(const std::string& address, std::uint16_t port);

  // At most this many datagrams are read (and dropped when not for us) per receive() call, so
  // a flood of foreign traffic cannot stall the loop.
  static constexpr int kMaxReadsPerReceive = 64;

 private:
  UdpRadio(DatagramSocket socket, int self_id, const Clock& clock)
      : socket_(std::move(socket)), self_id_(self_id), clock_(clock) {}

  DatagramSocket socket_;
  int self_id_;
  const Clock& clock_;
  sockaddr_in dest_{};
  RadioCounters counters_;
  std::array<std::uint8_t, kMaxRadioFrame> tx_{};
  std::array<std::uint8_t, kMaxRadioFrame> rx_{};
};

}  // namespace commap::hal
