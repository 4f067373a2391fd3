// The wire protocol between robots: the messages (state and paths, poll and reply, reading
// batches with a per-peer summary for relay, plan directives and their acks, the final merge),
// their fixed maximum sizes, and the one encoder and bounds-checked decoder. Every datagram is
//   header: u8 version | u8 type | u16 sender | u64 sequence        (12 bytes, little-endian)
//   body:   the message's fields (layout in README.md)
//   tag:    HMAC-SHA256 of header and body with the team key         (32 bytes)
// and fits one radio payload. Decoding checks size, version, sender, then the tag (so a forged
// datagram is refused before any field of it is read), then replay, then every field.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <variant>

#include "common/capacities.hpp"
#include "common/pose.hpp"
#include "common/vec2.hpp"
#include "firmware/wire/auth.hpp"
#include "hal/radio.hpp"

namespace commap::firmware::wire {

// 3: a state carries the graph strategy's plan step in a field of its own (version 2 sent it in
// `teammate`); 2: a reading carries a flags byte (kReadingCensored); version 1 had none.
inline constexpr std::uint8_t kWireVersion = 3;
inline constexpr std::size_t kHeaderBytes = 12;
inline constexpr std::size_t kMaxDatagram = hal::kMaxRadioPayload;
inline constexpr std::size_t kMaxBody = kMaxDatagram - kHeaderBytes - kTagBytes;
inline constexpr std::size_t kMinDatagram = kHeaderBytes + kTagBytes;
inline constexpr int kMaxPathPoints = 16;
inline constexpr int kMaxBatchReadings = 20;
inline constexpr int kMaxSummaryPeers = static_cast<int>(capacity::kSummaryPeers);
inline constexpr std::uint16_t kToAll = 0xffff;
inline constexpr std::uint16_t kNoStep = 0xffff;  // StateMsg::step of a robot without a graph plan
// Every coordinate on the wire is within this many metres of the map origin (a building).
inline constexpr double kMaxCoordinate_m = 1e5;
// Received signal strengths outside this range are not physical.
inline constexpr float kMinRssi_dbm = -120.0f, kMaxRssi_dbm = 0.0f;

enum class MsgType : std::uint8_t { kState = 1, kPoll, kReply, kReadings, kDirective, kAck, kRmDirective };

struct Path {
  std::uint8_t count = 0;
  std::array<Vec2, kMaxPathPoints> points{};
};

// A robot's pose and the waypoints it is driving through (`own`: its pose, then the waypoints
// from the one it approaches; only the pose when it has no path), with its teammate's (PM's
// joint waypoints of the other pairs come from these; a silent teammate's position at a poll
// is predicted from them, firmware/README.md "Censored readings").
struct StateMsg {
  Pose2 pose;
  std::uint8_t mode = 0;           // the mission state machine's state, for telemetry
  std::uint16_t teammate = kToAll; // its partner (PM; an RM follower's leader); kToAll: none
  std::uint16_t step = kNoStep;    // graph strategy: the step of the team's plan it is at
  Path own;
  Path teammate_path;
};

struct PollMsg {
  std::uint32_t poll_id = 0;
  std::uint16_t target = kToAll;  // kToAll: every teammate in range answers
};

// The reply's signal, as the poller's radio heard it, is the reading.
struct ReplyMsg {
  std::uint32_t poll_id = 0;
  std::uint16_t to = 0;  // the poller
  Pose2 pose;            // the replier's pose when it replied (the reading's source)
};

struct WireReading {
  std::uint16_t robot = 0;  // the robot that took it
  std::uint32_t seq = 0;    // its sequence number at that robot: (robot, seq) is the reading's id
  Vec2 src, dst;            // transmitter and receiver positions, metres
  float rssi_dbm = 0.0f;
  std::uint8_t walls = 0;   // wall crossings of src-dst on the map (the map-aware mean's input)
  // A poll without a reply: the signal was below rssi_dbm (the link's cutoff), not at it.
  bool censored = false;
};
// The reading's flags byte on the wire; any other bit is malformed.
inline constexpr std::uint8_t kReadingCensored = 0x01;

// Which readings a robot holds of each taker: every seq below `held_below`.
struct SummaryEntry {
  std::uint16_t robot = 0;
  std::uint32_t held_below = 0;
};

struct ReadingsMsg {
  std::uint16_t to = kToAll;
  bool final_merge = false;  // part of the rendezvous merge at the mission's end
  std::uint8_t summary_count = 0;
  std::array<SummaryEntry, kMaxSummaryPeers> summary{};
  std::uint8_t count = 0;
  std::array<WireReading, kMaxBatchReadings> readings{};
};
// A full readings message fits one datagram: to, flags, the summary, the count, then readings
// of {u16 robot, u32 seq, 4 f64, f32 rssi, u8 walls, u8 flags}.
inline constexpr std::size_t kWireReadingBytes = 2 + 4 + 4 * 8 + 4 + 1 + 1;
inline constexpr std::size_t kMaxReadingsBody = 2 + 1 + 1 + kMaxSummaryPeers * 6 + 1 + kMaxBatchReadings * kWireReadingBytes;
static_assert(kMaxReadingsBody <= kMaxBody, "a full readings message must fit one datagram");

struct DirectiveMsg {
  std::uint32_t plan_id = 0;
  std::uint16_t follower = 0;
  Vec2 target, backup;
  std::int64_t deadline_ms = 0;  // mission time by which both must be at their targets
};

struct AckMsg {
  std::uint32_t plan_id = 0;
  std::uint16_t leader = 0;
};

// RM (seed 000 III B): a leader's plan for one follower: wait at `safe` until the leader stands
// at `centre`, then visit `waypoints` in order; at the last one, no link to the leader sends it
// to `backup`. Acked with an AckMsg of the same plan_id.
struct RmDirectiveMsg {
  std::uint32_t plan_id = 0;
  std::uint16_t follower = 0;
  Vec2 centre, safe, backup;
  std::int64_t deadline_ms = 0;  // mission time by which the follower should be at `safe`
  Path waypoints;                // P_f, after safe (up to 12 are planned; the wire holds 16)
};

using Body = std::variant<StateMsg, PollMsg, ReplyMsg, ReadingsMsg, DirectiveMsg, AckMsg, RmDirectiveMsg>;

struct Message {
  std::uint16_t sender = 0;
  std::uint64_t seq = 0;
  Body body;
  MsgType type() const { return static_cast<MsgType>(body.index() + 1); }
};

enum class Rejection : std::uint8_t {
  kNone,
  kTruncated,       // shorter than header and tag
  kOversize,        // longer than one radio payload
  kBadVersion,
  kBadSender,       // sender id outside the team's range, or not the radio's sender
  kForged,          // the tag does not verify
  kReplayed,        // this (sender, seq) was accepted before
  kTooOld,          // seq too far behind the sender's newest
  kBadType,
  kMalformed,       // a length or count beyond the body or a capacity, trailing bytes
  kImpossibleValue, // non-finite, or outside a building, or an RSSI outside -120..0 dBm
  kCount
};
const char* describe(Rejection r);

struct WireCounters {
  std::array<std::uint64_t, static_cast<std::size_t>(Rejection::kCount)> rejected{};
  std::uint64_t accepted = 0;
  std::uint64_t rejected_total() const {
    std::uint64_t n = 0;
    for (std::size_t i = 1; i < rejected.size(); ++i) n += rejected[i];
    return n;
  }
};

// Encodes and signs `m` into out; returns the datagram's size, or 0 when out is too small or a
// field is out of its range (a count over capacity, a non-finite value).
std::size_t encode(const Message& m, const TeamKey& key, std::span<std::uint8_t> out);

// Decodes one datagram. expected_sender >= 0 requires the header's sender to be the radio's.
// On success records the sequence in `window`; any rejection is counted and changes nothing
// else (out is left as it was).
Rejection decode(std::span<const std::uint8_t> datagram, const TeamKey& key, ReplayWindow& window,
                 WireCounters& counters, Message& out, int expected_sender = -1);

}  // namespace commap::firmware::wire
