// commap-sim's lockstep loop over firmware::Node, and the program's run.
#include "tools/commap-sim/simulation.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <optional>

#include "common/file_io.hpp"
#include "common/rng.hpp"
#include "estimation/map_file.hpp"
#include "hal/fake/fake_rssi.hpp"
#include "tools/commap-sim/graph_routes.hpp"
#include "tools/lib/cli.hpp"

namespace commap::sim {

namespace {

// Set by SIGINT or SIGTERM: the mission stops at the next step and nothing is written.
volatile std::sig_atomic_t g_stop_signal = 0;
// When the first one came (CLOCK_MONOTONIC, whole milliseconds).
volatile std::sig_atomic_t g_stop_ms = 0;
// A second signal this soon after the first is the same interrupt delivered twice (`timeout`
// and GNU parallel signal the program and its process group), not a user's second Ctrl-C.
constexpr long kRepeatMs = 1000;

long monotonic_ms() {
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);  // async-signal-safe
  return static_cast<long>(t.tv_sec % 1000000) * 1000 + t.tv_nsec / 1000000;
}

extern "C" void on_stop_signal(int sig) {
  if (g_stop_signal == 0) {
    g_stop_signal = sig;
    g_stop_ms = static_cast<std::sig_atomic_t>(monotonic_ms());
    return;
  }
  if (monotonic_ms() - g_stop_ms < kRepeatMs) return;
  // A second Ctrl-C ends the program at once (the signal is blocked in its handler, so it is
  // delivered, with the default action, on return).
  std::signal(sig, SIG_DFL);
  ::raise(sig);
}

// Catches SIGINT and SIGTERM unless they are ignored (a background job of a shell), and ignores
// SIGPIPE so that a closed stdout is a write error (reported at exit), not a silent death
// before the outputs are written.
void install_signal_handlers() {
  for (const int sig : {SIGINT, SIGTERM}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    ::sigaction(sig, &sa, nullptr);
  }
  std::signal(SIGPIPE, SIG_IGN);
}

// The exit status of a program ended by `sig`, as a shell reports it (130 for Ctrl-C).
int interrupted_exit(int sig) { return 128 + sig; }

double wall_now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

hal::Nanos seconds(double s) { return static_cast<hal::Nanos>(std::llround(s * 1e9)); }

}  // namespace

firmware::MissionConfig mission_config(const SimOptions& o, const SimWorld& w, int robot) {
  firmware::MissionConfig c;
  c.self = robot;
  c.strategy = o.strategy;
  for (int i = 0; i < o.robots; ++i) {
    firmware::Member m;
    m.id = i;
    m.mac = hal::fake::sim_mac(i);
    if (o.strategy == firmware::Strategy::kPm) {
      m.role = i % 2 == 0 ? firmware::Role::kLeader : firmware::Role::kFollower;
      m.partner = i % 2 == 0 ? i + 1 : i - 1;
    } else if (o.strategy == firmware::Strategy::kRm) {
      const int leader = rm_leader_of(i, rm_group(o));
      m.role = i == leader ? firmware::Role::kLeader : firmware::Role::kFollower;
      m.partner = i == leader ? -1 : leader;
    } else {
      m.role = firmware::Role::kSolo;
      m.partner = -1;
    }
    (void)c.team.members.push_back(m);  // robots <= kMaxTeam (check_options)
  }
  c.limits.minutes = o.minutes;
  c.limits.range_m = w.range_m();
  // A poll without a reply is a reading below the world's cutoff (within the wire's -120..0 dBm).
  c.limits.link_cutoff_dbm = std::clamp(w.params().cutoff_dbm, -120.0, 0.0);
  c.seed = stream_seed(o.seed, Stream::kMission, robot);
  c.start = w.starts()[static_cast<std::size_t>(robot)];
  c.model.mean = o.mean;  // the leaders plan on the same prior the team is scored with
  // Budgets by work, never by time: a fit makes at most fit_evaluations data passes and the
  // planner scores every candidate, so a mission does not depend on the machine.
  c.wall_clock_budgets = false;
  return c;
}

firmware::wire::TeamKey team_key(std::uint64_t seed) {
  std::array<std::uint8_t, firmware::wire::kKeyBytes> k{};
  SplitMix64 g(splitmix64_mix(seed ^ 0x7ea3c0de7ea3c0deULL));
  for (std::size_t i = 0; i < k.size(); i += 8) {
    const std::uint64_t v = g.next();
    for (std::size_t b = 0; b < 8 && i + b < k.size(); ++b) k[i + b] = static_cast<std::uint8_t>(v >> (8 * b));
  }
  return firmware::wire::TeamKey(k);
}

Simulation::Simulation(const SimOptions& o, const SimWorld& world) : options_(o), world_(world) {}
Simulation::~Simulation() = default;

Result<std::unique_ptr<Simulation>> Simulation::create(const SimOptions& o, const SimWorld& world) {
  std::unique_ptr<Simulation> s(new Simulation(o, world));
  auto travel = planning::TravelTable::build(world.free_space());
  if (!travel.ok()) return Error{"travel table: " + travel.error().message};
  s->travel_ = std::move(travel.value());
  FleetSettings fs;
  fs.starts = world.starts();
  fs.pose_noise_m = o.pose_noise_m;
  fs.loss = o.loss;
  fs.seed = o.seed;
  s->fleet_ = std::make_unique<SimFleet>(world.signal(), fs);
  const firmware::World fw{&world.grid(), &world.free_space(), s->travel_.get()};
  const firmware::wire::TeamKey key = team_key(o.seed);
  std::optional<GraphRoutes> routes;
  if (o.strategy == firmware::Strategy::kGraph) {
    auto r = graph_routes(o, world);
    if (!r.ok()) return r.error();
    routes = std::move(r.value());
    if (!o.quiet)
      std::fprintf(stderr, "graph plan: %zu nodes, %zu links, %zu configurations, %lld moves (%s)%s\n", routes->nodes,
                   routes->links, routes->steps, routes->total_moves, routes->method.c_str(),
                   routes->truncated ? "; routes cut at the firmware's step limit" : "");
  }
  for (int i = 0; i < o.robots; ++i) {
    SimBoard& b = s->fleet_->board(i);
    const firmware::Board board{&s->fleet_->clock(), &b.base(),       &s->fleet_->rssi(i),
                                &s->fleet_->radio(i), b.pose_source(), &s->timer_};
    firmware::MissionConfig mc = mission_config(o, world, i);
    if (routes) mc.graph_route = routes->routes[static_cast<std::size_t>(i)];
    auto node = firmware::Node::create(mc, board, fw, key);
    if (!node.ok()) return Error{"robot " + std::to_string(i) + ": " + node.error().message};
    s->nodes_.push_back(std::move(node.value()));
  }
  const auto n = static_cast<std::size_t>(o.robots);
  s->killed_.assign(n, false);
  s->kill_at_.assign(n, -1);
  for (const Kill& k : o.kills) s->kill_at_[static_cast<std::size_t>(k.robot)] = seconds(k.minute * 60.0);
  s->robot_jobs_.assign(n, 0);
  s->robot_job_modelled_s_.assign(n, 0.0);
  s->robot_job_wall_s_.assign(n, 0.0);
  s->off_free_steps_.assign(n, 0);
  estimation::ModelConfig team_model;
  team_model.mean = o.mean;
  s->team_ = std::make_unique<TeamMap>(team_model, world.test_pairs(),
                                       static_cast<std::uint32_t>(o.first_fit_evaluations),
                                       static_cast<std::uint32_t>(o.fit_evaluations), s->cost_);
  s->team_->use_wall_pieces(world.grid());
  s->end_ = seconds(o.minutes * 60.0) + kFinalMergeGrace;
  // Sized for the whole mission: a row per 30 s (and the final one), a point per robot per second.
  s->rows_.reserve(static_cast<std::size_t>(s->end_ / kSamplePeriod) + 2);
  s->trajectories_.resize(n);
  s->headings_.resize(n);
  for (int i = 0; i < o.robots; ++i) {
    auto& t = s->trajectories_[static_cast<std::size_t>(i)];
    auto& h = s->headings_[static_cast<std::size_t>(i)];
    t.reserve(static_cast<std::size_t>(s->end_ / kTrajectoryPeriod) + 2);
    h.reserve(t.capacity());
    const Pose2 p = s->fleet_->board(i).true_pose();
    t.push_back({p.x, p.y});
    h.push_back(p.yaw);
  }
  s->tty_ = ::isatty(STDOUT_FILENO) == 1;
  s->wall_start_ = wall_now_s();
  return s;
}

double Simulation::off_free_space_s(int i) const {
  return static_cast<double>(off_free_steps_[static_cast<std::size_t>(i)]) * static_cast<double>(kStep) / 1e9;
}

double Simulation::mean_distance() const {
  double d = 0.0;
  for (const auto& n : nodes_) d += n->distance_m();
  return nodes_.empty() ? 0.0 : d / static_cast<double>(nodes_.size());
}

void Simulation::sample() {
  // The union of the team's readings by (robot, seq): a killed robot's readings merged before
  // it stopped stay; what it held afterwards is lost with it.
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    if (killed_[i]) continue;
    team_->merge(nodes_[i]->readings());
    team_->merge(nodes_[i]->censored());  // polls without a reply (estimation/README.md, "Censored readings")
  }
  const RefitOutcome f = team_->refit();
  if (f.report.fitted) {
    last_fit_s_ = f.modelled_s;
    last_fit_wall_s_ = f.wall_s;
  }
  last_eval_ = team_->evaluate(world_.params().cutoff_dbm);
  MetricsRow r;
  r.t_s = static_cast<double>(now()) / 1e9;
  r.rmse_db = last_eval_.rmse_db;
  r.mean_std_db = last_eval_.mean_std_db;
  r.cover95 = last_eval_.cover95;
  r.rmse_link_db = last_eval_.rmse_link_db;
  r.brier = last_eval_.brier;
  r.readings = team_->readings();
  r.distance_m = mean_distance();
  r.fit_s = last_fit_s_;
  if (rows_.size() < rows_.capacity()) rows_.push_back(r);
}

bool Simulation::step() {
  if (now() >= end_) return false;
  fleet_->step(kStep);
  const hal::Nanos t = now();
  const auto n = nodes_.size();
  for (std::size_t i = 0; i < n; ++i)
    if (!killed_[i] && kill_at_[i] >= 0 && t >= kill_at_[i]) {
      // The robot is switched off: its node stops for good and runs no more, and its base is
      // powered down (the emulator has no command watchdog of its own, and nobody polls the
      // driver any more to send the zero setpoint).
      nodes_[i]->halt();
      fleet_->board(static_cast<int>(i)).emulator().set_powered(false);
      killed_[i] = true;
    }
  for (std::size_t i = 0; i < n; ++i) {
    const Pose2 p = fleet_->board(static_cast<int>(i)).true_pose();
    if (!world_.free_space().is_free(Vec2{p.x, p.y})) ++off_free_steps_[i];
  }
  for (std::size_t i = 0; i < n; ++i)
    if (!killed_[i]) nodes_[i]->run_due();
  for (std::size_t i = 0; i < n; ++i) {
    if (killed_[i] || !nodes_[i]->job_waiting()) continue;
    const firmware::JobReport r = nodes_[i]->run_job();
    const hal::Nanos cost = job_cost(cost_, r);
    nodes_[i]->job_done(t + cost);
    ++jobs_;
    ++robot_jobs_[i];
    robot_job_modelled_s_[i] += static_cast<double>(cost) / 1e9;
    robot_job_wall_s_[i] += r.wall_s;
  }
  if (t >= next_point_) {
    for (std::size_t i = 0; i < n; ++i) {
      auto& tr = trajectories_[i];
      const Pose2 p = fleet_->board(static_cast<int>(i)).true_pose();
      if (tr.size() < tr.capacity()) {
        tr.push_back({p.x, p.y});
        headings_[i].push_back(p.yaw);
      }
    }
    next_point_ += kTrajectoryPeriod;
  }
  if (t >= next_sample_) {
    sample();
    next_sample_ += kSamplePeriod;
  }
  ++steps_;
  return now() < end_;
}

void Simulation::print_progress(std::FILE* out, bool final_line) {
  const double sim_s = static_cast<double>(now()) / 1e9;
  const double wall = wall_now_s() - wall_start_;
  char line[200], rmse[32] = "     -", sd[32] = "    -";
  // Before the first fit there is no map to score: a dash, not a perfect-looking 0.00.
  if (team_->fits() > 0) {
    std::snprintf(rmse, sizeof rmse, "%6.2f", last_eval_.rmse_db);
    std::snprintf(sd, sizeof sd, "%5.2f", last_eval_.mean_std_db);
  }
  std::snprintf(line, sizeof line, "t %6.1f min  readings %6zu  RMSE %s dB  mean std %s dB  x%.1f real time",
                sim_s / 60.0, team_->readings(), rmse, sd, wall > 0.0 ? sim_s / wall : 0.0);
  if (tty_) std::fprintf(out, "\r%s%s", line, final_line ? "\n" : "");
  else std::fprintf(out, "%s\n", line);
  std::fflush(out);
}

bool Simulation::run(std::FILE* progress, const volatile std::sig_atomic_t* stop) {
  // On a terminal the line is redrawn every 5 simulated seconds, otherwise one line a minute.
  const hal::Nanos every = tty_ ? 5 * hal::kNanosPerSecond : 60 * hal::kNanosPerSecond;
  next_progress_ = every;
  while (step()) {
    if (stop != nullptr && *stop != 0) {
      if (progress != nullptr && tty_) std::fputc('\n', progress);  // end the redrawn line
      return false;
    }
    // Once the progress stream fails (a closed pipe: `| head -1`) the mission goes on silently;
    // its outputs are the product, and the failed stream is reported at exit.
    if (progress != nullptr && std::ferror(progress)) progress = nullptr;
    if (progress != nullptr && now() >= next_progress_) {
      print_progress(progress, false);
      next_progress_ += every;
    }
  }
  if (progress != nullptr && !std::ferror(progress)) print_progress(progress, tty_);
  return true;
}

void Simulation::finish() {
  // The final row, unless a sample fell on the last step already.
  if (rows_.empty() || rows_.back().t_s * 1e9 < static_cast<double>(now()) - 1.0) sample();
  // The final map scored again with the link probability's Brier score (summary.json): the same
  // posterior, so RMSE, std and coverage are those of the last row.
  last_eval_ = team_->evaluate(world_.params().cutoff_dbm);
}

RunSummary Simulation::summary() const {
  RunSummary s;
  s.options = options_;
  s.env_yaml = world_.yaml();
  s.mission_s = static_cast<double>(now()) / 1e9;
  s.final_eval = last_eval_;
  s.final_readings = team_->readings();
  s.mean_distance_m = mean_distance();
  s.team_fits = team_->fits();
  s.team_fit_wall_s = team_->total_wall_s();
  s.last_fit_wall_s = last_fit_wall_s_;
  s.jobs = jobs_;
  s.steps = steps_;
  s.medium = fleet_->medium().counters();
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const firmware::Node& nd = *nodes_[i];
    RobotSummary r;
    r.id = nd.id();
    r.role = role_name(nd.role());
    r.mode = firmware::to_string(nd.mode());
    r.distance_m = nd.distance_m();
    r.readings = nd.readings().size();
    r.killed = killed_[i];
    for (const Kill& k : options_.kills)
      if (k.robot == static_cast<int>(i)) r.killed_at_min = k.minute;
    r.counters = nd.counters();
    r.time = nd.time_split();
    r.jobs = robot_jobs_[i];
    r.jobs_modelled_s = robot_job_modelled_s_[i];
    r.jobs_wall_s = robot_job_wall_s_[i];
    r.off_free_space_s = off_free_space_s(static_cast<int>(i));
    s.robots.push_back(r);
  }
  return s;
}

int run_simulation(const SimOptions& o) {
  const double wall0 = wall_now_s();
  WorldSettings ws;
  ws.env = o.env;
  ws.signal_file = o.signal_file;
  ws.signal_settings = o.signal_settings;
  ws.robots = o.robots;
  ws.seed = o.seed;
  const auto loaded = SimWorld::load(ws);
  if (!loaded) {
    std::fprintf(stderr, "commap-sim: %s\n", loaded.error().message.c_str());
    return tools::exit_status(loaded.error());
  }
  const auto& world = loaded.value();
  // Before the folder is made or cleared: --out the map's own folder may hold its image.
  if (const Status st = out_dir_overwrites_input(o.out_dir, {world->yaml(), world->map().info.image_path, o.signal_file});
      !st) {
    std::fprintf(stderr, "commap-sim: %s\n", st.error().message.c_str());
    return tools::kExitBadInput;
  }
  if (o.check_only) {
    if (!o.quiet)
      std::printf("commap-sim: %d robot%s, %s, %s, %g minute%s, seed %llu: checked, not run\n", o.robots,
                  tools::plural(o.robots), strategy_name(o.strategy), o.env.c_str(), o.minutes, o.minutes == 1.0 ? "" : "s",
                  static_cast<unsigned long long>(o.seed));
    return tools::kExitOk;
  }
  // After the world: a bad --env leaves no folder behind.
  if (const Status st = prepare_out_dir(o.out_dir); !st) {
    std::fprintf(stderr, "commap-sim: %s\n", st.error().message.c_str());
    return tools::exit_status(st.error());
  }
  auto created = Simulation::create(o, *world);
  if (!created) {
    std::fprintf(stderr, "commap-sim: %s\n", created.error().message.c_str());
    return tools::kExitBadInput;
  }
  const std::unique_ptr<Simulation> sim = std::move(created.value());
  // An earlier run's set stays until this run's whole set is written (publish_outputs).
  install_signal_handlers();
  if (!o.quiet) {
    std::printf("commap-sim: %d robot%s, %s, %s, %g minute%s, seed %llu -> %s\n", o.robots, tools::plural(o.robots),
                strategy_name(o.strategy), o.env.c_str(), o.minutes, o.minutes == 1.0 ? "" : "s", static_cast<unsigned long long>(o.seed),
                o.out_dir.c_str());
    std::fflush(stdout);
  }
  if (!sim->run(o.quiet ? nullptr : stdout, &g_stop_signal)) {
    std::fprintf(stderr,
                 "commap-sim: interrupted at %.1f of %g simulated minutes: nothing written to %s (what it held is left "
                 "as it was)\n",
                 static_cast<double>(sim->now()) / 60e9, o.minutes, o.out_dir.c_str());
    return interrupted_exit(g_stop_signal);
  }
  sim->finish();
  if (sim->team_map().readings() == 0) {
    // Nothing to fit, so no map to save: say why instead of writing an empty result.
    bool all_killed = true;
    std::size_t lost = 0;
    double last_kill_min = 0.0;
    for (int i = 0; i < sim->robots(); ++i) {
      all_killed = all_killed && sim->killed(i);
      lost += sim->node(i).readings().size();
    }
    for (const Kill& k : o.kills) last_kill_min = std::max(last_kill_min, k.minute);
    if (all_killed) {
      const std::string what = lost == 0 ? std::string("they had taken no reading")
                                         : "the " + std::to_string(lost) + " readings they took were lost with them";
      std::fprintf(stderr,
                   "commap-sim: --kill stopped every robot (the last at minute %g) before the team's map merged any of "
                   "their readings (it merges every %g minutes): %s; no map, nothing written to %s (what it held is "
                   "left as it was)\n",
                   last_kill_min, static_cast<double>(kSamplePeriod) / 60e9, what.c_str(), o.out_dir.c_str());
      return tools::kExitBadInput;
    }
    // A reading is the signal between two robots: with one left running (--kill 0@0 of two)
    // the mission's length and the losses were not the reason, though the message said so.
    int killed = 0;
    std::string kills;
    for (int i = 0; i < sim->robots(); ++i) killed += sim->killed(i) ? 1 : 0;
    for (const Kill& k : o.kills) {
      char one[64];
      std::snprintf(one, sizeof one, "%s--kill %d@%g", kills.empty() ? "" : " ", k.robot, k.minute);
      kills += one;
    }
    if (killed > 0 && sim->robots() - killed < 2) {
      std::fprintf(stderr,
                   "commap-sim: %s left %d of the %d robots running before the team's map merged a reading, and a reading "
                   "is the signal between two robots: no map, nothing written to %s (what it held is left as it was)\n",
                   kills.c_str(), sim->robots() - killed, sim->robots(), o.out_dir.c_str());
      return tools::kExitBadInput;
    }
    std::fprintf(stderr,
                 "commap-sim: the team took no readings in its %g-minute mission (too short a --minutes, or a --loss that loses every datagram): no map, nothing written "
                 "to %s (what it held is left as it was)\n",
                 o.minutes, o.out_dir.c_str());
    return tools::kExitBadInput;
  }
  const std::string dir = o.out_dir + "/";
  const std::string stage = staging_dir(o.out_dir) + "/";
  if (std::error_code ec; !std::filesystem::create_directories(stage, ec) && ec) {
    std::fprintf(stderr, "commap-sim: --out %s: cannot make the folder %s for the new outputs: %s\n", o.out_dir.c_str(),
                 stage.c_str(), ec.message().c_str());
    return tools::kExitBadInput;
  }
  RunSummary summary = sim->summary();
  estimation::MapMeta meta;
  meta.fit_time_ms = sim->last_fit_wall_s() * 1e3;
  meta.env = o.env;
  meta.has_bounds = true;
  const auto b = world->bounds();
  std::copy(b.begin(), b.end(), meta.bounds);
  // Each file is written whole or not at all (AtomicFile) into the staging folder, summary.json
  // last, then the set is published; a Ctrl-C is looked at between files.
  auto stopped = [] { return g_stop_signal != 0; };
  // The outputs' writers' Status as this chain's message ("" when written).
  auto message_of = [](const Status& st) { return st ? std::string() : st.error().message; };
  auto text = [&](const std::string& path, const std::string& t) { return message_of(write_text(path, t)); };
  std::string err = text(stage + "metrics.csv", format_metrics_csv(sim->rows()));
  if (err.empty() && !stopped())
    err = message_of(estimation::save_map_file(stage + "map.cmap", sim->team_map().map(), meta, true));
  if (err.empty() && !stopped())
    err = text(stage + "trajectories.csv",
                     format_trajectories_csv(sim->trajectories(), sim->headings(), static_cast<double>(kTrajectoryPeriod) / 1e9));
  if (err.empty() && !stopped()) err = message_of(write_metrics_png(stage + "metrics.png", sim->rows()));
  if (err.empty() && !stopped()) {
    const Pose2& s0 = world->starts().front();
    err = message_of(write_map_png(stage + "map.png", *world, sim->team_map().map(), {s0.x, s0.y}, sim->trajectories()));
  }
  summary.wall_s = wall_now_s() - wall0;
  if (err.empty() && !stopped()) err = text(stage + "summary.json", format_summary_json(summary));
  // A signal during the renames no longer stops them: the set is then whole.
  const bool complete = err.empty() && !stopped();
  if (complete) err = message_of(publish_outputs(o.out_dir));
  else discard_staged(o.out_dir);
  if (!complete && err.empty()) {
    std::fprintf(stderr, "commap-sim: interrupted while writing the outputs: nothing written to %s (what it held is left as it was)\n",
                 o.out_dir.c_str());
    return interrupted_exit(g_stop_signal);
  }
  if (!err.empty()) {
    // A failure names the output, not its staging copy.
    for (std::size_t at; (at = err.find(stage)) != std::string::npos;) err.replace(at, stage.size(), dir);
    std::fprintf(stderr, "commap-sim: %s (nothing written to %s: what it held is left as it was)\n", err.c_str(),
                 o.out_dir.c_str());
    return tools::kExitBadInput;
  }
  if (o.timing_report)
    for (int i = 0; i < sim->robots(); ++i) {
      std::printf("== robot %d\n", i);
      std::fflush(stdout);
      sim->node(i).write_report(stdout);
    }
  if (!o.quiet)
    std::printf("commap-sim: %.0f s simulated in %.1f s (x%.1f); final RMSE %.2f dB, mean std %.2f dB, %zu readings\n"
                "  wrote %smetrics.csv, %strajectories.csv, %ssummary.json, %smap.cmap; pictures: %smetrics.png, %smap.png\n",
                summary.mission_s, summary.wall_s, summary.wall_s > 0 ? summary.mission_s / summary.wall_s : 0.0,
                summary.final_eval.rmse_db, summary.final_eval.mean_std_db, summary.final_readings, dir.c_str(),
                dir.c_str(), dir.c_str(), dir.c_str(), dir.c_str(), dir.c_str());
  return tools::kExitOk;
}

}  // namespace commap::sim
