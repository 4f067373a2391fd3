// The node's radio: every datagram authenticated and decoded, polls and their replies (a reply
// heard is a reading, a teammate silent through the window a censored one), the state
// broadcast with both paths of the pair, and the relay of the readings a teammate lacks
// according to its summary (see firmware/README.md, "Relay" and "Censored readings"); and the
// TeamLink the missions talk to the team through.
#include <algorithm>
#include <climits>
#include <cmath>
#include <optional>

#include "firmware/node_impl.hpp"
#include "firmware/node_condition.hpp"
#include "firmware/node_status.hpp"
#include "planning/wall_count.hpp"

namespace commap::firmware {

namespace {
constexpr hal::Nanos kConnectedWithin = 2500 * hal::kNanosPerMilli;  // state messages come at 1 Hz
constexpr std::uint32_t kProbePollId = 0;  // a probe's (Node::Impl::probe); the periodic polls count from 1
constexpr hal::Nanos kReplyWithin = 2 * kSecond;        // a reply to an older poll is not a reading
constexpr hal::Nanos kSignalFresh = 1 * kSecond;        // the RSSI must be of this reply
// A silent teammate's position at the poll is its last state message, if that came at most this
// long before the poll: states come at 1 Hz, so this allows two lost in a row, and at cruise
// speed (0.45 m/s) the teammate moved at most 1.4 m since, below the map's lengthscales (metres).
// Older, the reading would be placed where the teammate no longer was: none is taken.
constexpr hal::Nanos kPeerPositionFresh = 3 * kSecond;
// Older than that, its last state still predicts where it is, for a while (firmware/README.md,
// "Censored readings"). Standing still (its state says it waits here, is stopped or finished),
// it stays where it was until something it hears moves it; but it
// moves off at cruise speed once it does, so the bound is what the team harness measured
// honest (the 95th percentile of the error under 2 m), not the whole wait; and one
// that waits for its teammate leaves after the team's silence limit (stands_still_for).
constexpr hal::Nanos kPeerStillFresh = 60 * kSecond;
// Following a path, it advances along it at about the follower's cruise speed (slower at the
// turns and the goal, so the prediction runs ahead: clamped at the path's end, and trusted for
// at most this long, at which 0.45 m/s is 9 m along).
constexpr hal::Nanos kPeerPathFresh = 20 * kSecond;
constexpr std::size_t kMaxDatagramsPerTick = 64;
constexpr int kRelayDatagrams = 4, kFinalRelayDatagrams = 12;
constexpr hal::Nanos kRelayMargin = 100 * hal::kNanosPerMilli;
constexpr hal::Nanos kSummaryLag = 1500 * hal::kNanosPerMilli;  // summaries come every second

wire::Path to_wire(const planning::Path& p, std::size_t from, Vec2 start) {
  // At most kMaxPathPoints: the start, then waypoints from `from`, thinned evenly.
  wire::Path w;
  w.points[w.count++] = start;
  const std::size_t n = p.waypoints.size() > from ? p.waypoints.size() - from : 0;
  const std::size_t room = wire::kMaxPathPoints - 1;
  for (std::size_t k = 0; k < std::min(n, room); ++k) {
    const std::size_t i = n <= room ? from + k : from + (k * (n - 1)) / (room - 1);
    w.points[w.count++] = p.waypoints[i];
  }
  return w;
}

// How long a robot whose last state said `facts` stays where it was, unheard: one that stands
// for good (stopped, finished) as long as the prediction is trusted; one that waits here for its
// teammate leaves for its backup (or to find it) once it has heard nothing from it for
// `silence`, and unheard by us it may be unheard by its teammate too: at most that. Any other
// (driving, or about to: planning, directing) is not placed by standing (0).
hal::Nanos stands_still_for(std::uint8_t facts, hal::Nanos silence) {
  if ((facts & (wire::StateFacts::kStopped | wire::StateFacts::kFinished)) != 0) return kPeerStillFresh;
  if ((facts & wire::StateFacts::kWaitsHere) != 0) return std::min(kPeerStillFresh, silence);
  return 0;
}

// The point `along_m` metres along the path from its first point, or its end.
Vec2 along_path(const wire::Path& path, double along_m) {
  Vec2 at = path.points[0];
  for (std::size_t i = 1; i < path.count; ++i) {
    const Vec2 b = path.points[i];
    const double len = distance(at, b);
    if (along_m <= len) {
      const double f = len > 1e-9 ? along_m / len : 0.0;
      return {at.x + (b.x - at.x) * f, at.y + (b.y - at.y) * f};
    }
    along_m -= len;
    at = b;
  }
  return at;
}

// Where the teammate whose last state is `p` was at `at` (no later datagram of it heard), or
// nothing: its last pose while fresh, or while it stood still; else its path walked at
// `speed_m_s` from that pose; else unknown (never a guess).
std::optional<Vec2> predict_place(const Peer& p, hal::Nanos at, double speed_m_s, hal::Nanos silence, CensoredPlace& how) {
  if (p.last_state < 0) return std::nullopt;
  const hal::Nanos age = at - p.last_state;
  const Vec2 pose{p.state.pose.x, p.state.pose.y};
  if (age <= kPeerPositionFresh) {
    how = CensoredPlace::kDirect;
    return pose;
  }
  // own: its pose, then the waypoints it has still to pass (send_state); one point: no path.
  if (p.state.own.count >= 2) {
    if (age > kPeerPathFresh) return std::nullopt;
    how = CensoredPlace::kPath;
    wire::Path path = p.state.own;
    path.points[0] = pose;
    return along_path(path, speed_m_s * static_cast<double>(age) / 1e9);
  }
  if (age <= stands_still_for(p.state.facts, silence)) {
    how = CensoredPlace::kStill;
    return pose;
  }
  return std::nullopt;  // driving without a path yet (one is coming), or too old
}
}  // namespace

bool Node::Impl::send(const wire::Body& body) {
  wire::Message m;
  m.sender = static_cast<std::uint16_t>(config.self);
  m.seq = tx_seq++;
  m.body = body;
  std::array<std::uint8_t, wire::kMaxDatagram> buf;
  const wire::Encoded n = wire::encode(m, key, buf);
  if (!n.ok() || board.radio->send(std::span<const std::uint8_t>(buf.data(), n.value())) != hal::SendResult::kSent) {
    ++counters.send_failures;
    return false;
  }
  return true;
}

bool Node::Impl::connected(int peer, hal::Nanos t) const {
  if (peer < 0 || peer >= ReadingLog::kMaxTakers) return false;
  const Peer& p = peers[static_cast<std::size_t>(peer)];
  return p.last_heard >= 0 && t - p.last_heard <= kConnectedWithin;
}

bool Node::Impl::two_way(int peer, hal::Nanos t) const {
  if (!connected(peer, t)) return false;
  const Peer& p = peers[static_cast<std::size_t>(peer)];
  return p.last_heard_us >= 0 && t - p.last_heard_us <= seconds(2.0 * poll_period_s + 1.0);
}

bool Node::Impl::hears_us_now(int peer, hal::Nanos t) const {
  if (!connected(peer, t)) return false;
  const Peer& p = peers[static_cast<std::size_t>(peer)];
  return p.last_heard_us >= 0 && t - p.last_heard_us <= kConnectedWithin;
}

void Node::Impl::probe(int peer, hal::Nanos t) {
  if (peer < 0 || peer >= ReadingLog::kMaxTakers || t < next_probe) return;
  next_probe = t + kSecond;
  wire::PollMsg p;
  p.poll_id = kProbePollId;
  p.target = static_cast<std::uint16_t>(peer);
  if (send(p)) ++counters.probes_sent;
}

const Peer& Node::Impl::peer(int id) const {
  static const Peer kNobody{};  // never heard, not of the team
  if (id < 0 || id >= ReadingLog::kMaxTakers) return kNobody;
  return peers[static_cast<std::size_t>(id)];
}

// The seed discards what a leader and its follower measure while the leader plans.
bool Node::Impl::discarding() const { return mission->discarding(); }

void Node::Impl::task_radio() {
  hal::ReceivedDatagram d;
  for (std::size_t i = 0; i < kMaxDatagramsPerTick && board.radio->receive(d); ++i) {
    const wire::Decoded m = wire::decode(d.payload(), key, replay, wire_counters, d.sender_id);
    if (!m.ok()) {  // counted by kind in wire_counters
      ++counters.datagrams_rejected;
      continue;
    }
    if (halted) continue;
    on_message(m.value(), d);
  }
}

void Node::Impl::on_message(const wire::Message& m, const hal::ReceivedDatagram& d) {
  const hal::Nanos t = now();
  if (m.sender >= ReadingLog::kMaxTakers || !peers[m.sender].known) return;  // not of this team
  Peer& p = peers[m.sender];
  p.last_heard = t;
  (void)d;
  switch (m.type()) {
    case wire::MsgType::kState:
      p.state = std::get<wire::StateMsg>(m.body);
      p.last_state = t;
      break;
    case wire::MsgType::kPoll: {
      const auto& poll = std::get<wire::PollMsg>(m.body);
      if (poll.target != wire::kToAll && poll.target != config.self) break;
      // Lost, it has no pose to give: its reply would place the poller's reading wrongly. Its
      // state messages still reach the poller, which so counts the silence as a lost reply,
      // not as a signal below the cutoff.
      if (!pose_fresh) {
        ++counters.replies_withheld;
        break;
      }
      wire::ReplyMsg r;
      r.poll_id = poll.poll_id;
      r.to = m.sender;
      r.pose = pose;
      if (send(r)) ++counters.replies_sent;
      break;
    }
    case wire::MsgType::kReply: on_reply(m, std::get<wire::ReplyMsg>(m.body), t); break;
    case wire::MsgType::kReadings: on_readings(m, std::get<wire::ReadingsMsg>(m.body)); break;
    case wire::MsgType::kDirective: {
      const auto& dir = std::get<wire::DirectiveMsg>(m.body);
      if (self->role == Role::kFollower && m.sender == partner && dir.follower == config.self) mission->on_directive(dir, t);
      break;
    }
    case wire::MsgType::kAck:
      p.last_heard_us = t;
      if (self->role == Role::kLeader) mission->on_ack(m.sender, std::get<wire::AckMsg>(m.body));
      break;
    case wire::MsgType::kRmDirective: {
      const auto& dir = std::get<wire::RmDirectiveMsg>(m.body);
      if (self->role == Role::kFollower && m.sender == partner && dir.follower == config.self) mission->on_rm_directive(dir, t);
      break;
    }
  }
}

void Node::Impl::on_reply(const wire::Message& m, const wire::ReplyMsg& r, hal::Nanos t) {
  if (r.to != config.self) return;
  peers[m.sender].last_heard_us = t;  // a reply to one of our polls, late or not
  if (r.poll_id == kProbePollId) return;  // a probe's: it hears us, never a reading
  if (r.poll_id != pending_poll.id || t - pending_poll.sent > kReplyWithin) return;
  // It answered within the window: not silent, whatever becomes of the signal below.
  pending_poll.replied |= std::uint64_t{1} << m.sender;
  const std::optional<hal::RssiReading> s = board.rssi->query(peers[m.sender].mac);
  if (!s || s->age > kSignalFresh || !std::isfinite(s->signal_dbm)) return;
  if (pending_poll.discard || discarding()) {
    ++counters.readings_discarded;
    return;
  }
  // Lost, this robot does not know where it is: the reading's destination would be a guess.
  if (!pose_fresh) {
    ++counters.readings_pose_lost;
    return;
  }
  if (take_reading({r.pose.x, r.pose.y}, {pose.x, pose.y}, s->signal_dbm, false, t)) ++counters.readings_taken;
}

bool Node::Impl::take_reading(Vec2 src, Vec2 dst, double rssi_dbm, bool censored, hal::Nanos t) {
  estimation::Reading reading;
  reading.pair.src = src;
  reading.pair.dst = dst;
  const int walls = planning::grid_wall_count(*world.grid, src, dst);
  reading.pair.walls = static_cast<std::uint16_t>(std::clamp(walls, 0, 255));
  reading.rssi_dbm = rssi_dbm;
  reading.robot = static_cast<std::uint16_t>(config.self);
  reading.seq = next_reading_seq;  // one sequence for both kinds: relay summaries cover both
  reading.censored = censored;
  switch (log.add(reading, t)) {
    case ReadingLog::AddResult::kAdded: ++next_reading_seq; return true;
    case ReadingLog::AddResult::kFull: ++counters.readings_full; return false;
    default: return false;
  }
}

void Node::Impl::on_readings(const wire::Message& m, const wire::ReadingsMsg& r) {
  Peer& p = peers[m.sender];
  // Its summary is what it holds now: relay sends it what lies above.
  p.summary_known = true;
  for (std::size_t i = 0; i < r.summary_count; ++i) {
    const wire::SummaryEntry& e = r.summary[i];
    if (e.robot >= ReadingLog::kMaxTakers) continue;
    // A summary made before our last batch reached it does not show that batch; keep assuming
    // it arrived until a summary made well after it says otherwise.
    const bool recent = p.sent_at[e.robot] > 0 && now() - p.sent_at[e.robot] < kSummaryLag;
    p.holds_below[e.robot] = recent ? std::max(e.held_below, p.sent_below[e.robot]) : e.held_below;
  }
  p.summary_at = now();
  if (r.to != wire::kToAll && r.to != config.self) return;
  for (std::size_t i = 0; i < r.count; ++i) {
    const wire::WireReading& w = r.readings[i];
    estimation::Reading reading;
    reading.pair.src = w.src;
    reading.pair.dst = w.dst;
    reading.pair.walls = w.walls;
    reading.rssi_dbm = w.rssi_dbm;
    reading.robot = w.robot;
    reading.seq = w.seq;
    reading.censored = w.censored;
    switch (log.add(reading, now())) {
      case ReadingLog::AddResult::kAdded: ++(w.censored ? counters.censored_relayed_in : counters.readings_relayed_in); break;
      case ReadingLog::AddResult::kDuplicate: ++counters.readings_duplicate; break;
      case ReadingLog::AddResult::kFull: ++counters.readings_full; break;
      default: break;
    }
  }
}

void Node::Impl::send_state() {
  wire::StateMsg s;
  s.pose = pose;
  s.teammate = partner >= 0 ? static_cast<std::uint16_t>(partner) : wire::kToAll;
  // From the waypoint it is approaching: those passed are behind it, not on its way.
  s.own = follower.active() ? to_wire(follower.path(), std::max<std::size_t>(follower.next(), 1), {pose.x, pose.y})
                            : to_wire({}, 0, {pose.x, pose.y});
  if (partner >= 0) {
    const Peer& p = peers[static_cast<std::size_t>(partner)];
    if (p.last_state >= 0) s.teammate_path = p.state.own;
  }
  mission->fill_state(s);  // the facts its teammates act on; an RM leader's centre, a graph robot's step
  // A robot that stands for good says that instead. One whose base is down or whose pose is lost
  // stands (task_follow): the team hears it stopped, not in the step its mission is in (the wire
  // has no "lost"; firmware/README.md, "The mode says so"). A halted one sends nothing more
  // (task_comms).
  if (condition_of(board.base->state(), have_pose && !pose_fresh) != Condition::kNominal) {
    s.facts = wire::StateFacts::kStopped;
  } else if (finished) {
    s.facts = wire::StateFacts::kFinished;
  }
  (void)send(s);
}

void Node::Impl::send_poll(hal::Nanos t) {
  // A reply to the previous poll is no longer taken (on_reply wants this one's id): close it.
  if (pending_poll.open) close_poll(t);
  wire::PollMsg p;
  p.poll_id = ++poll_id;
  p.target = wire::kToAll;
  // The new id first: a reply to an older poll is refused from now on.
  pending_poll = {poll_id, t, discarding(), false, have_pose && pose_fresh, {pose.x, pose.y}, 0};
  if (!send(p)) return;  // not sent: its silence says nothing (it stays closed)
  ++counters.polls_sent;
  pending_poll.open = true;
}

void Node::Impl::close_poll(hal::Nanos t) {
  pending_poll.open = false;
  // Its own pose lost when it polled: no destination to put a reading at (on_reply has the pose
  // of the moment a reply arrives; a censored reading has only the poll's).
  if (!pending_poll.placed) return;
  const bool discard = pending_poll.discard || discarding();
  for (const Member& mb : config.team.members) {
    if (mb.id == config.self || ((pending_poll.replied >> mb.id) & 1u) != 0) continue;
    const Peer& p = peers[static_cast<std::size_t>(mb.id)];
    // Heard after the poll was sent (a late reply among them): the link was up, the reply lost or
    // late; a censored reading would say the signal was below the cutoff.
    if (p.last_heard > pending_poll.sent) {
      ++counters.replies_lost;
      continue;
    }
    // Its position at the poll: its last state if recent enough, else what that state predicts
    // (standing still, or along its path) while that holds; never a guess.
    CensoredPlace how = CensoredPlace::kDirect;
    const std::optional<Vec2> src = predict_place(p, pending_poll.sent, config.limits.cruise_m_s,
                                                      seconds(config.limits.leader_silence_s), how);
    if (!src) {
      ++counters.censored_unplaced;
      continue;
    }
    if (discard) {
      ++counters.censored_discarded;
      continue;
    }
    if (!take_reading(*src, pending_poll.at, config.limits.link_cutoff_dbm, true, t)) continue;
    ++counters.censored_taken;
    if (how == CensoredPlace::kStill) ++counters.censored_still;
    if (how == CensoredPlace::kPath) ++counters.censored_on_path;
    censored_places[static_cast<std::size_t>(censored_placed++ % censored_places.size())] = {mb.id, pending_poll.sent,
                                                                                              *src, how};
  }
}

void Node::Impl::relay(hal::Nanos t, bool final_merge) {
  wire::ReadingsMsg msg;
  msg.final_merge = final_merge;
  std::array<int, kMaxTeam> takers{};
  const std::size_t nt = log.takers(takers);
  for (std::size_t i = 0; i < nt && msg.summary_count < wire::kMaxSummaryPeers; ++i)
    msg.summary[msg.summary_count++] = {static_cast<std::uint16_t>(takers[i]), log.held_below(takers[i])};
  // For each teammate in range whose summary we know, the readings it lacks, a few datagrams a round.
  int budget = final_merge ? kFinalRelayDatagrams : kRelayDatagrams;
  bool sent_any = false;
  for (const Member& m : config.team.members) {
    if (budget <= 0) break;
    if (m.id == config.self || !connected(m.id, t)) continue;
    Peer& p = peers[static_cast<std::size_t>(m.id)];
    if (!p.summary_known) continue;
    for (std::size_t i = 0; i < nt && budget > 0; ++i) {
      const int r = takers[i];
      // Everyone in range of a teammate that lacks readings would send them. The taker sends its
      // own at once; the others send only readings they held well before the teammate's summary
      // was made (so that it had the chance to hear them where they did, and still lacks them):
      // a summary is up to a second old, and would otherwise make every robot in range resend
      // what the teammate got in the meantime.
      const hal::Nanos before = r == config.self ? INT64_MAX : p.summary_at - kRelayMargin;
      std::uint32_t& below = p.holds_below[static_cast<std::size_t>(r)];
      while (budget > 0) {
        const std::size_t n = log.readings_of(r, below, relay_buf, before);
        if (n == 0) break;
        msg.count = 0;
        for (std::size_t k = 0; k < n; ++k) {
          const estimation::Reading& x = relay_buf[k];
          msg.readings[msg.count++] = {x.robot, x.seq, x.pair.src, x.pair.dst, static_cast<float>(x.rssi_dbm),
                                       static_cast<std::uint8_t>(std::min<int>(x.pair.walls, 255)), x.censored};
        }
        msg.to = wire::kToAll;  // whoever else lacks them takes them too
        if (!send(msg)) return;
        sent_any = true;
        --budget;
        // Assume it arrives, at every teammate in range that lacked the same readings (it is a
        // broadcast); their next summaries correct us where it did not.
        const std::uint32_t from = relay_buf[0].seq, next = relay_buf[n - 1].seq + 1;
        for (const Member& q : config.team.members) {
          if (q.id == config.self || q.id == m.id || !connected(q.id, t)) continue;
          Peer& pq = peers[static_cast<std::size_t>(q.id)];
          std::uint32_t& qb = pq.holds_below[static_cast<std::size_t>(r)];
          if (qb >= from && qb < next) {
            qb = next;
            pq.sent_below[static_cast<std::size_t>(r)] = next;
            pq.sent_at[static_cast<std::size_t>(r)] = t;
          }
        }
        below = next;
        p.sent_below[static_cast<std::size_t>(r)] = next;
        p.sent_at[static_cast<std::size_t>(r)] = t;
        if (n < relay_buf.size()) break;
      }
    }
  }
  if (!sent_any) {
    msg.count = 0;
    (void)send(msg);
  }
}

void Node::Impl::task_comms() {
  if (halted) return;
  const hal::Nanos t = now();
  // The radio task runs first in the period: every reply within the window has been seen.
  if (pending_poll.open && t - pending_poll.sent > kReplyWithin) close_poll(t);
  if (t >= next_state) {
    send_state();
    next_state = t + kSecond;
  }
  if (!finished && t >= next_poll) {
    send_poll(t);
    next_poll += seconds(poll_period_s);
    if (next_poll <= t) next_poll = t + seconds(poll_period_s);
  }
  if (t >= next_relay) {
    relay(t, finished);
    next_relay = t + kSecond;
  }
}

}  // namespace commap::firmware
