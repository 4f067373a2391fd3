// commap-sim's boards and fleet.
#include "tools/commap-sim/sim_board.hpp"

#include <cmath>

#include "tools/commap-sim/sim_world.hpp"

namespace commap::sim {

Pose2 compose(const Pose2& o, const Pose2& l) {
  const double c = std::cos(o.yaw), s = std::sin(o.yaw);
  return Pose2{o.x + c * l.x - s * l.y, o.y + s * l.x + c * l.y, wrap_angle(o.yaw + l.yaw)};
}

std::optional<PoseEstimate> NoisyPoseSource::pose(hal::Nanos now) {
  const Pose2 t = truth_(ctx_);
  PoseEstimate e;
  const double yaw_sigma = sigma_;  // radians per metre of sigma (see the header)
  e.x = t.x + sigma_ * noise_.next();
  e.y = t.y + sigma_ * noise_.next();
  e.yaw = wrap_angle(t.yaw + yaw_sigma * noise_.next());
  e.covariance = {sigma_ * sigma_, 0.0, 0.0, sigma_ * sigma_, 0.0, yaw_sigma * yaw_sigma};
  e.stamp = now;
  return e;
}

namespace {
hal::fake::KobukiEmulatorConfig emulator_config(std::uint64_t seed) {
  hal::fake::KobukiEmulatorConfig c;
  c.seed = seed;  // no faults: the byte protocol is exercised, the stream is clean
  return c;
}
}  // namespace

SimBoard::SimBoard(int id, const Pose2& start, double pose_noise_m, std::uint64_t seed)
    : id_(id), start_(start), emulator_(emulator_config(stream_seed(seed, Stream::kEmulator, id))),
      pipe_(emulator_), base_(pipe_) {
  if (pose_noise_m > 0.0)
    pose_.emplace([](const void* ctx) { return static_cast<const SimBoard*>(ctx)->true_pose(); }, this, pose_noise_m,
                  stream_seed(seed, Stream::kPoseNoise, id));
}

std::optional<double> SimLinks::signal_dbm(int from, int to) const {
  const auto n = static_cast<int>(boards_.size());
  if (from < 0 || to < 0 || from >= n || to >= n || from == to) return std::nullopt;
  const Pose2 a = boards_[static_cast<std::size_t>(from)]->true_pose();
  const Pose2 b = boards_[static_cast<std::size_t>(to)]->true_pose();
  const Vec2 tx{a.x, a.y}, rx{b.x, b.y};
  double mean;
  if (static_cast<std::size_t>(from) < capacity::kMaxTeam && static_cast<std::size_t>(to) < capacity::kMaxTeam) {
    LastMean& last = last_[from][to];
    if (!(last.tx == tx && last.rx == rx)) last = {tx, rx, world_.mean_dbm(tx, rx, from)};
    mean = last.mean_dbm;
  } else {
    mean = world_.mean_dbm(tx, rx, from);
  }
  return hal::fake::noisy_reading(world_.params(), mean, noise_.next());
}

namespace {
hal::fake::MediumConfig medium_config(const FleetSettings& s) {
  hal::fake::MediumConfig c;
  c.loss = s.loss;
  c.seed = stream_seed(s.seed, Stream::kMedium);
  return c;
}
}  // namespace

SimFleet::SimFleet(const hal::fake::TrueSignal& world, const FleetSettings& s)
    : links_(world, boards_, stream_seed(s.seed, Stream::kLinkNoise)) {
  for (std::size_t i = 0; i < s.starts.size(); ++i)
    boards_.push_back(std::make_unique<SimBoard>(static_cast<int>(i), s.starts[i], s.pose_noise_m, s.seed));
  medium_ = std::make_unique<hal::fake::RadioMedium>(static_cast<int>(boards_.size()), links_, clock_, medium_config(s));
  for (std::size_t i = 0; i < boards_.size(); ++i)
    rssi_.push_back(std::make_unique<hal::fake::FakeRssiSource>(*medium_, static_cast<int>(i), clock_));
}

void SimFleet::step(hal::Nanos dt) {
  clock_.advance(dt);
  for (auto& b : boards_) b->step(dt);
}

}  // namespace commap::sim
