// What a node reports of itself: its mission mode (telemetry: reports, logs, metrics; the wire
// carries the facts its teammates act on instead, wire::StateFacts), where its mission time went,
// its counters and what a planning job did. Shared by the Node and its mission classes
// (firmware/mission/).
#pragma once

#include <cstddef>
#include <cstdint>

namespace commap::firmware {

// The mission state machine's states, for telemetry (never sent: a state message says facts).
enum class Mode : std::uint8_t {
  kConnect = 0,   // PM (1): waiting to hear the teammate
  kPlanning,      // PM (2): the leader's job runs; standing still
  kDirective,     // PM (2-3): leader sent targets and deadline, waiting for the ack
  kWaiting,       // follower: waiting for a directive
  kDriving,       // PM (4) / RAND: driving to the target, polling and relaying
  kArrived,       // PM (5): at the target, waiting to be connected before the deadline
  kBackup,        // PM (6): driving to or waiting at the backup until reconnected
  kStopped,       // halted (killed); a safety stop (bumper, cliff, wheel drop, watchdog) leaves the step as it is
  kFinished,      // the mission time is over: final merge
  kSafe,          // RM (3) follower: at its safe destination, waiting for the leader at the centre
  kSurvey,        // RM (4): the follower drives its waypoints; the leader stands at the centre
};
const char* to_string(Mode m);

// Where a robot's mission time went (seconds, from the mission start to its end or halt), by
// what it was doing at each mission period: every period is in exactly one of them, so they
// sum to the mission's length (issue 19: a robot never waits without a reason it can name).
struct TimeSplit {
  double driving_s = 0.0;          // following a path (to a target, a backup or a destination)
  double planning_s = 0.0;         // standing while its plan or its path is computed
  double waiting_partner_s = 0.0;  // standing until its teammate is heard, acks, arrives or directs
  double at_backup_s = 0.0;        // standing at its backup (or failing to reach it), waiting to reconnect
  double safety_s = 0.0;           // stopped by safety (bumper, cliff, wheel drop, watchdog)
  double no_pose_s = 0.0;          // no pose to drive on
};

struct NodeCounters {
  std::uint64_t polls_sent = 0, replies_sent = 0;
  std::uint64_t readings_taken = 0;          // own readings stored
  std::uint64_t readings_discarded = 0;      // taken while the pair was planning (the seed discards them)
  std::uint64_t readings_relayed_in = 0;     // new readings from teammates
  std::uint64_t readings_duplicate = 0;      // relayed readings already held
  std::uint64_t readings_full = 0;           // refused: the log is full (readings or censored)
  // Censored readings (a poll a teammate did not answer: the link was below the cutoff).
  std::uint64_t censored_taken = 0;          // own censored readings stored
  std::uint64_t censored_relayed_in = 0;     // new censored readings from teammates
  std::uint64_t censored_discarded = 0;      // silent while the pair was planning (as readings_discarded)
  std::uint64_t censored_unplaced = 0;       // silent, but its position at the poll unknown or stale: none taken
  // Of censored_taken, placed by its last state's prediction rather than a state under 3 s old:
  std::uint64_t censored_still = 0;          // ... standing still (its last pose, up to 60 s)
  std::uint64_t censored_on_path = 0;        // ... advanced along its broadcast path (up to 20 s)
  std::uint64_t replies_lost = 0;            // no reply, but heard within the window: a lost datagram, none taken
  // One count per kind of choice (issue 19: `plans` counted all three):
  std::uint64_t plans = 0;                   // PM / RM leader: plans found (targets, or a region)
  std::uint64_t destinations = 0;            // RAND: destinations drawn and a path asked for
  std::uint64_t configurations = 0;          // graph: the plan's configurations measured
  std::uint64_t replans_connected = 0, backups_taken = 0, deadlines_missed = 0;
  // Directives (PM and RM), one per plan and follower: sent = acked + given up (+ the one in flight).
  std::uint64_t directives_sent = 0, directives_acked = 0;
  std::uint64_t directives_resent = 0;       // retransmissions of unacked directives (datagrams)
  std::uint64_t directives_given_up = 0;     // never acked within the give-up time: the leader replanned
  std::uint64_t acks_late = 0;               // an ack of a directive already given up
  std::uint64_t directives_stale = 0;        // follower: a new directive already past its deadline
  // A PM leader that stood for a while without hearing its follower went to find it (its
  // backup, then where it was last heard); see firmware/README.md, "When the pair loses touch".
  std::uint64_t partner_searches = 0;
  // A PM follower on its way to its backup heard its leader replanning and stopped to wait.
  std::uint64_t backup_holds = 0;
  std::uint64_t leader_silences = 0;         // follower gave up on its leader
  std::uint64_t follower_silences = 0;       // PM leader at its target gave up on a silent follower
  std::uint64_t safety_stops = 0;
  std::uint64_t jobs = 0;
  std::uint64_t datagrams_rejected = 0;      // wire::decode refused (see wire_counters)
  std::uint64_t send_failures = 0;
  std::uint64_t pose_lost = 0;               // times the pose was lost (after it was first known)
  std::uint64_t pose_back = 0;               // times it came back
  std::uint64_t readings_pose_lost = 0;      // replies heard while this robot's pose was lost: no reading
  std::uint64_t replies_withheld = 0;        // polls not answered while its pose was lost (no pose to send)
  std::uint64_t probes_sent = 0;             // PM leader: polls to its follower alone before it plans (never readings)
  std::uint64_t acks_repeated = 0;           // PM follower: acks of its directive sent again unasked
};

// What one job did, for the simulator's cost model and the fit_s metric.
struct JobReport {
  bool fitted = false;
  std::size_t readings = 0;        // in the GP at the fit
  int inducing = 0;
  std::uint32_t evaluations = 0;   // GP data passes
  int candidates_scored = 0;       // PM utilities computed
  int paths = 0;                   // distance fields computed
  double wall_s = 0.0;             // measured, for reports only (never fed back into the mission)
};

}  // namespace commap::firmware
