// The external pose source fed from a UDP socket: each pose() call first drains (a bounded
// number of) waiting datagrams into the ExternalPoseSource, then answers from it.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <utility>

#include "common/capacities.hpp"
#include "common/result.hpp"
#include "hal/clock.hpp"
#include "hal/linux/datagram_socket.hpp"
#include "hal/pose/external_pose_source.hpp"

namespace commap::hal {

struct UdpPoseConfig {
  ExternalPoseConfig pose;
  std::string bind_address = "127.0.0.1";  // the localiser usually runs on the robot's laptop
  std::uint16_t port = 47710;              // 0: any free port (tests)
};

class UdpPoseSource final : public PoseSource {
 public:
  // Opens the socket, or an Error naming the setting that failed.
  static Result<std::unique_ptr<UdpPoseSource>> open(const UdpPoseConfig& config, const Clock& clock);
  UdpPoseSource(const UdpPoseSource&) = delete;
  UdpPoseSource& operator=(const UdpPoseSource&) = delete;

  std::optional<PoseEstimate> pose(Nanos now) override;
  const ExternalPoseCounters& counters() const { return source_.counters(); }
  std::uint64_t oversize() const { return oversize_; }
  std::uint64_t socket_errors() const { return socket_errors_; }
  std::uint16_t bound_port() const { return socket_.bound_port(); }
  PoseSourceDrops drops() const override;

  static constexpr int kMaxReadsPerPoll = capacity::kPoseDatagramsPerPoll;

 private:
  UdpPoseSource(DatagramSocket socket, const UdpPoseConfig& c, const Clock& clock)
      : socket_(std::move(socket)), clock_(clock), source_(c.pose) {}

  DatagramSocket socket_;
  const Clock& clock_;
  ExternalPoseSource source_;
  std::uint64_t oversize_ = 0;
  std::uint64_t queue_full_ = 0;  // the kernel's count (SO_RXQ_OVFL)
  std::uint64_t socket_errors_ = 0;
  std::array<std::uint8_t, kPoseDatagramBytes> buf_{};
};

}  // namespace commap::hal
