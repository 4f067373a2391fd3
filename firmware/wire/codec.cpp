// The wire protocol's encoder and decoder (see messages.hpp). Writer and Reader keep every
// access inside the buffer; one that runs out, or finds a value out of range, stops and says
// which, and the caller returns (decode: counts) it.
#include <bit>
#include <cmath>
#include <cstring>

#include "common/le_bytes.hpp"
#include "firmware/wire/messages.hpp"

namespace commap::firmware::wire {
namespace {

class Writer {
 public:
  explicit Writer(std::span<std::uint8_t> out) : out_(out) {}
  bool ok() const { return ok_; }
  EncodeError error() const { return error_; }
  std::size_t size() const { return pos_; }
  void u8(std::uint8_t v) { if (room(1)) out_[pos_++] = v; }
  void u16(std::uint16_t v) { if (room(2)) { le::put_u16(&out_[pos_], v); pos_ += 2; } }
  void u32(std::uint32_t v) { if (room(4)) { le::put_u32(&out_[pos_], v); pos_ += 4; } }
  void u64(std::uint64_t v) { if (room(8)) { le::put_u64(&out_[pos_], v); pos_ += 8; } }
  void f32(float v) {
    if (!std::isfinite(v)) fail();
    u32(std::bit_cast<std::uint32_t>(v));
  }
  void f64(double v) {
    if (!std::isfinite(v) || std::abs(v) > kMaxCoordinate_m * 10) fail();
    u64(std::bit_cast<std::uint64_t>(v));
  }
  void vec(Vec2 p) { f64(p.x); f64(p.y); }
  void pose(const Pose2& p) { f64(p.x); f64(p.y); f64(p.yaw); }
  // A value decode would refuse (the first error is the one said).
  void fail() { stop(EncodeError::kOutOfRange); }

 private:
  bool room(std::size_t n) {
    if (ok_ && out_.size() - pos_ < n) stop(EncodeError::kNoRoom);
    return ok_;
  }
  void stop(EncodeError e) {
    if (ok_) error_ = e;
    ok_ = false;
  }
  std::span<std::uint8_t> out_;
  std::size_t pos_ = 0;
  bool ok_ = true;
  EncodeError error_ = EncodeError::kOutOfRange;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> in) : in_(in) {}
  DecodeError error() const { return error_; }
  bool ok() const { return ok_; }
  bool at_end() const { return pos_ == in_.size(); }
  std::uint8_t u8() { return have(1) ? in_[pos_++] : 0; }
  std::uint16_t u16() { if (!have(2)) return 0; const auto v = le::get_u16(&in_[pos_]); pos_ += 2; return v; }
  std::uint32_t u32() { if (!have(4)) return 0; const auto v = le::get_u32(&in_[pos_]); pos_ += 4; return v; }
  std::uint64_t u64() { if (!have(8)) return 0; const auto v = le::get_u64(&in_[pos_]); pos_ += 8; return v; }
  double coord() {
    const double v = std::bit_cast<double>(u64());
    if (!std::isfinite(v) || std::abs(v) > kMaxCoordinate_m) impossible();
    return v;
  }
  Vec2 vec() { const double x = coord(); return {x, coord()}; }
  Pose2 pose() {
    Pose2 p;
    p.x = coord();
    p.y = coord();
    const double yaw = std::bit_cast<double>(u64());
    if (!std::isfinite(yaw) || std::abs(yaw) > 4.0) impossible();  // (-pi, pi] with slack
    p.yaw = wrap_angle(yaw);
    return p;
  }
  float rssi() {
    const float v = std::bit_cast<float>(u32());
    if (!(v >= kMinRssi_dbm && v <= kMaxRssi_dbm)) impossible();  // NaN too
    return v;
  }
  // A count that must not exceed `capacity`.
  std::uint8_t count(int capacity) {
    const std::uint8_t n = u8();
    if (n > capacity) malformed();
    return ok() ? n : 0;
  }
  void malformed() { stop(DecodeError::kMalformed); }
  void impossible() { stop(DecodeError::kImpossibleValue); }

 private:
  bool have(std::size_t n) {
    if (!ok() || in_.size() - pos_ < n) { malformed(); return false; }
    return true;
  }
  // The first error is the one said.
  void stop(DecodeError e) {
    if (ok_) error_ = e;
    ok_ = false;
  }
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  bool ok_ = true;
  DecodeError error_ = DecodeError::kMalformed;
};

void write_path(Writer& w, const Path& p) {
  if (p.count > kMaxPathPoints) return w.fail();
  w.u8(p.count);
  for (int i = 0; i < p.count; ++i) w.vec(p.points[static_cast<std::size_t>(i)]);
}
Path read_path(Reader& r) {
  Path p;
  p.count = r.count(kMaxPathPoints);
  for (int i = 0; i < p.count; ++i) p.points[static_cast<std::size_t>(i)] = r.vec();
  return p;
}

void write_body(Writer& w, const StateMsg& m) {
  w.pose(m.pose);
  w.u8(m.facts);
  w.u16(m.teammate);
  w.u16(m.step);
  write_path(w, m.own);
  write_path(w, m.teammate_path);
}
void write_body(Writer& w, const PollMsg& m) { w.u32(m.poll_id); w.u16(m.target); }
void write_body(Writer& w, const ReplyMsg& m) { w.u32(m.poll_id); w.u16(m.to); w.pose(m.pose); }
void write_body(Writer& w, const ReadingsMsg& m) {
  if (m.summary_count > kMaxSummaryPeers || m.count > kMaxBatchReadings) return w.fail();
  w.u16(m.to);
  w.u8(m.final_merge ? 1 : 0);
  w.u8(m.summary_count);
  for (int i = 0; i < m.summary_count; ++i) {
    const SummaryEntry& e = m.summary[static_cast<std::size_t>(i)];
    w.u16(e.robot);
    w.u32(e.held_below);
  }
  w.u8(m.count);
  for (int i = 0; i < m.count; ++i) {
    const WireReading& r = m.readings[static_cast<std::size_t>(i)];
    if (!(r.rssi_dbm >= kMinRssi_dbm && r.rssi_dbm <= kMaxRssi_dbm)) return w.fail();
    w.u16(r.robot);
    w.u32(r.seq);
    w.vec(r.src);
    w.vec(r.dst);
    w.f32(r.rssi_dbm);
    w.u8(r.walls);
    w.u8(r.censored ? kReadingCensored : 0);
  }
}
void write_body(Writer& w, const DirectiveMsg& m) {
  w.u32(m.plan_id);
  w.u16(m.follower);
  w.vec(m.target);
  w.vec(m.backup);
  w.u64(static_cast<std::uint64_t>(m.deadline_ms));
}
void write_body(Writer& w, const AckMsg& m) { w.u32(m.plan_id); w.u16(m.leader); }
void write_body(Writer& w, const RmDirectiveMsg& m) {
  w.u32(m.plan_id);
  w.u16(m.follower);
  w.vec(m.centre);
  w.vec(m.safe);
  w.vec(m.backup);
  w.u64(static_cast<std::uint64_t>(m.deadline_ms));
  write_path(w, m.waypoints);
}

Body read_body(Reader& r, MsgType type) {
  switch (type) {
    case MsgType::kState: {
      StateMsg m;
      m.pose = r.pose();
      m.facts = r.u8();  // every bit is a fact (StateFacts)
      m.teammate = r.u16();
      m.step = r.u16();
      m.own = read_path(r);
      m.teammate_path = read_path(r);
      return m;
    }
    case MsgType::kPoll: {
      PollMsg m;
      m.poll_id = r.u32();
      m.target = r.u16();
      return m;
    }
    case MsgType::kReply: {
      ReplyMsg m;
      m.poll_id = r.u32();
      m.to = r.u16();
      m.pose = r.pose();
      return m;
    }
    case MsgType::kReadings: {
      ReadingsMsg m;
      m.to = r.u16();
      const std::uint8_t flags = r.u8();
      if (flags > 1) r.malformed();
      m.final_merge = flags == 1;
      m.summary_count = r.count(kMaxSummaryPeers);
      for (int i = 0; i < m.summary_count; ++i) {
        SummaryEntry& e = m.summary[static_cast<std::size_t>(i)];
        e.robot = r.u16();
        e.held_below = r.u32();
      }
      m.count = r.count(kMaxBatchReadings);
      for (int i = 0; i < m.count; ++i) {
        WireReading& w = m.readings[static_cast<std::size_t>(i)];
        w.robot = r.u16();
        w.seq = r.u32();
        w.src = r.vec();
        w.dst = r.vec();
        w.rssi_dbm = r.rssi();
        w.walls = r.u8();
        // Strict: a bit this version does not define is not ignored (it may change the meaning).
        const std::uint8_t reading_flags = r.u8();
        if ((reading_flags & ~kReadingCensored) != 0) r.malformed();
        w.censored = (reading_flags & kReadingCensored) != 0;
      }
      return m;
    }
    case MsgType::kDirective: {
      DirectiveMsg m;
      m.plan_id = r.u32();
      m.follower = r.u16();
      m.target = r.vec();
      m.backup = r.vec();
      m.deadline_ms = static_cast<std::int64_t>(r.u64());
      if (m.deadline_ms < 0) r.impossible();
      return m;
    }
    case MsgType::kAck: {
      AckMsg m;
      m.plan_id = r.u32();
      m.leader = r.u16();
      return m;
    }
    case MsgType::kRmDirective: {
      RmDirectiveMsg m;
      m.plan_id = r.u32();
      m.follower = r.u16();
      m.centre = r.vec();
      m.safe = r.vec();
      m.backup = r.vec();
      m.deadline_ms = static_cast<std::int64_t>(r.u64());
      if (m.deadline_ms < 0) r.impossible();
      m.waypoints = read_path(r);
      return m;
    }
  }
  r.malformed();
  return PollMsg{};
}

}  // namespace

const char* to_string(DecodeError e) {
  switch (e) {
    case DecodeError::kTruncated: return "truncated";
    case DecodeError::kOversize: return "oversize";
    case DecodeError::kBadVersion: return "bad version";
    case DecodeError::kBadSender: return "bad sender";
    case DecodeError::kForged: return "forged (tag does not verify)";
    case DecodeError::kReplayed: return "replayed";
    case DecodeError::kTooOld: return "too old for the replay window";
    case DecodeError::kBadType: return "unknown message type";
    case DecodeError::kMalformed: return "malformed";
    case DecodeError::kImpossibleValue: return "impossible value";
    case DecodeError::kCount: break;
  }
  return "?";
}

const char* to_string(EncodeError e) {
  switch (e) {
    case EncodeError::kNoRoom: return "the buffer is smaller than the datagram";
    case EncodeError::kBadSender: return "sender id outside the team's range";
    case EncodeError::kOutOfRange: return "a count over its capacity or a value out of range";
  }
  return "?";
}

const char* fact_name(std::uint8_t bit) {
  switch (bit) {
    case StateFacts::kArrived: return "arrived";
    case StateFacts::kPlanning: return "planning";
    case StateFacts::kReplanning: return "replanning";
    case StateFacts::kAtSafePlace: return "at safe place";
    case StateFacts::kSurveying: return "surveying";
    case StateFacts::kWaitsHere: return "waits here";
    case StateFacts::kStopped: return "stopped";
    case StateFacts::kFinished: return "finished";
    default: return "?";
  }
}

Encoded encode(const Message& m, const TeamKey& key, std::span<std::uint8_t> out) {
  if (out.size() > kMaxDatagram) out = out.first(kMaxDatagram);
  if (m.sender >= ReplayWindow::kMaxSenders) return EncodeError::kBadSender;
  if (out.size() < kMinDatagram) return EncodeError::kNoRoom;
  Writer w(out.first(out.size() - kTagBytes));
  w.u8(kWireVersion);
  w.u8(static_cast<std::uint8_t>(m.type()));
  w.u16(m.sender);
  w.u64(m.seq);
  std::visit([&w](const auto& b) { write_body(w, b); }, m.body);
  if (!w.ok()) return w.error();
  const Tag tag = key.sign(out.first(w.size()));
  std::memcpy(out.data() + w.size(), tag.data(), kTagBytes);
  return w.size() + kTagBytes;
}

Decoded decode(std::span<const std::uint8_t> d, const TeamKey& key, ReplayWindow& window,
               WireCounters& counters, int expected_sender) {
  auto reject = [&counters](DecodeError e) {
    ++counters.rejected[static_cast<std::size_t>(e)];
    return e;
  };
  if (d.size() < kMinDatagram) return reject(DecodeError::kTruncated);
  if (d.size() > kMaxDatagram) return reject(DecodeError::kOversize);
  if (d[0] != kWireVersion) return reject(DecodeError::kBadVersion);
  const std::uint16_t sender = le::get_u16(&d[2]);
  if (sender >= ReplayWindow::kMaxSenders || (expected_sender >= 0 && sender != expected_sender))
    return reject(DecodeError::kBadSender);
  const std::span<const std::uint8_t> signed_part = d.first(d.size() - kTagBytes);
  if (!key.verify(signed_part, d.last<kTagBytes>())) return reject(DecodeError::kForged);
  const std::uint64_t seq = le::get_u64(&d[4]);
  switch (window.check(sender, seq)) {
    case ReplayWindow::Verdict::kFresh: break;
    case ReplayWindow::Verdict::kReplayed: return reject(DecodeError::kReplayed);
    case ReplayWindow::Verdict::kTooOld: return reject(DecodeError::kTooOld);
    case ReplayWindow::Verdict::kBadSender: return reject(DecodeError::kBadSender);
  }
  const std::uint8_t type = d[1];
  if (type < static_cast<std::uint8_t>(MsgType::kState) || type > static_cast<std::uint8_t>(MsgType::kRmDirective))
    return reject(DecodeError::kBadType);
  Reader r(signed_part.subspan(kHeaderBytes));
  Message m;
  m.sender = sender;
  m.seq = seq;
  m.body = read_body(r, static_cast<MsgType>(type));
  if (r.ok() && !r.at_end()) r.malformed();
  if (!r.ok()) return reject(r.error());
  window.accept(sender, seq);
  ++counters.accepted;
  return m;
}

}  // namespace commap::firmware::wire
