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
#include "common/fixed_result.hpp"
#include "common/pose.hpp"
#include "common/vec2.hpp"
#include "firmware/wire/auth.hpp"
#include "hal/radio.hpp"

namespace commap::firmware::wire {

// 4: a state carries the facts its teammates act on (StateFacts), not the sender's Mode;
// 3: a state carries the graph strategy's plan step in a field of its own (version 2 sent it in
// `teammate`); 2: a reading carries a flags byte (kReadingCensored); version 1 had none.
inline constexpr std::uint8_t kWireVersion = 4;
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

// What a robot's state message says it is doing, as the facts its teammates act on, each named
// for what it means to them (issue 19: the wire no longer carries the sender's state machine, the
// node's shared Mode, which is telemetry). Bits of StateMsg::facts; several can hold at once (all
// eight are defined: another fact needs a new version). Each mission class says its own
// (Mission::fill_state); the node replaces them by kStopped or kFinished when the robot stands
// for good. Who reads each: firmware/README.md, "Wire protocol".
struct StateFacts {
  // At its target: the PM follower's (read by its leader, which replans once both are there), an
  // RM follower's last waypoint (read by its leader, which ends the survey), a graph robot's
  // step place (read by its teammates, which poll once all are there); the leaders say it too.
  static constexpr std::uint8_t kArrived = 1u << 0;
  // A leader whose plan job runs: what its pair or group measures now is discarded (the seed
  // does; read by its followers).
  static constexpr std::uint8_t kPlanning = 1u << 1;
  // A leader choosing its followers' next targets (waiting for them, planning, directing): a
  // directive is coming, so a PM follower waits for it rather than leave for its backup.
  static constexpr std::uint8_t kReplanning = 1u << 2;
  // An RM follower at its safe place, waiting for its leader to stand at the centre (read by
  // the leader, which starts the survey once its round is there).
  static constexpr std::uint8_t kAtSafePlace = 1u << 3;
  // An RM leader standing at its centre while its followers visit their waypoints (read by a
  // follower at its safe place, which then starts them).
  static constexpr std::uint8_t kSurveying = 1u << 4;
  // It stands where it is waiting for a teammate, and leaves (for its backup, or to find the
  // teammate) once it has heard nothing of it for the team's silence limit: a teammate that no
  // longer hears it places its censored readings there that long (node_comms.cpp).
  static constexpr std::uint8_t kWaitsHere = 1u << 5;
  // Its base stands and will not drive on by itself: the base down or the pose lost (the wire
  // says no more: the pose is its last known one). A teammate places it there. (A halted robot
  // sends nothing more.)
  static constexpr std::uint8_t kStopped = 1u << 6;
  // The mission time is over: it stands for the final merge. A teammate places it there.
  static constexpr std::uint8_t kFinished = 1u << 7;
};
// The name of one fact ("arrived", "waits here"; a bit: StateFacts::kArrived...), for telemetry
// (commap-team); "?" for anything but a single bit.
const char* fact_name(std::uint8_t bit);

// A robot's pose and the waypoints it is driving through (`own`: its pose, then the waypoints
// from the one it approaches; only the pose when it has no path), with its teammate's (PM's
// joint waypoints of the other pairs come from these; a silent teammate's position at a poll
// is predicted from them, firmware/README.md "Censored readings").
struct StateMsg {
  Pose2 pose;
  std::uint8_t facts = 0;          // StateFacts bits: what its teammates act on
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

// Why decode refused a datagram (each kind counted in WireCounters, in this order of checks).
enum class DecodeError : std::uint8_t {
  kTruncated,       // shorter than header and tag
  kOversize,        // longer than one radio payload
  kBadVersion,
  kBadSender,       // sender id outside the team's range, or not the radio's sender
  kForged,          // the tag does not verify
  kReplayed,        // this (sender, seq) was accepted before
  kTooOld,          // seq too far behind the sender's newest
  kBadType,
  kMalformed,       // a length or count beyond the body or a capacity, a flag bit not defined, trailing bytes
  kImpossibleValue, // non-finite, or outside a building, or an RSSI outside -120..0 dBm
  kCount
};
const char* to_string(DecodeError e);

// Why encode made no datagram.
enum class EncodeError : std::uint8_t {
  kNoRoom,      // the buffer is smaller than the datagram
  kBadSender,   // a sender id the replay window cannot hold (decode would refuse it)
  kOutOfRange,  // a count over its capacity, a non-finite or out-of-range value (decode would refuse it)
};
const char* to_string(EncodeError e);

struct WireCounters {
  std::array<std::uint64_t, static_cast<std::size_t>(DecodeError::kCount)> rejected{};
  std::uint64_t accepted = 0;
  std::uint64_t rejected_total() const {
    std::uint64_t n = 0;
    for (const std::uint64_t r : rejected) n += r;
    return n;
  }
};

// The project's Result convention with a fixed error enum rather than Error: encode and decode
// run in the 50 Hz loop, which never allocates after init, and Error holds a std::string
// (common/fixed_result.hpp).
using Encoded = FixedResult<std::size_t, EncodeError>;  // the datagram's size in `out`
using Decoded = FixedResult<Message, DecodeError>;

// Encodes and signs `m` into out: the datagram's size, or why it would not decode.
Encoded encode(const Message& m, const TeamKey& key, std::span<std::uint8_t> out);

// Decodes one datagram. expected_sender >= 0 requires the header's sender to be the radio's.
// On success records the sequence in `window`; a refusal is counted in `counters` and changes
// nothing else.
Decoded decode(std::span<const std::uint8_t> datagram, const TeamKey& key, ReplayWindow& window,
               WireCounters& counters, int expected_sender = -1);

}  // namespace commap::firmware::wire
