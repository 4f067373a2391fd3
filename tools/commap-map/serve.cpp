// commap-map serve: one map held in a process that answers framed binary queries on stdin and
// stdout (predictions with P(link), a whole grid from one source, reloads), so that another
// program (the ROS map server, ros/) asks the C++ map itself instead of a second copy of the GP.
// The protocol is in tools/README.md, "commap-map serve".
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <csignal>
#include <cmath>
#include <cstring>
#include <thread>
#include <variant>

#include "common/file_io.hpp"
#include "common/le_bytes.hpp"
#include "planning/wall_count.hpp"
#include "tools/commap-map/map_tool.hpp"
#include "tools/lib/cli.hpp"
#include "tools/lib/link_score.hpp"
#include "tools/lib/serve_protocol.hpp"

namespace commap::map_tool {
namespace {

namespace proto = tools::serve;

bool read_all(int fd, std::uint8_t* p, std::size_t n, bool* eof) {
  std::size_t got = 0;
  while (got < n) {
    const ssize_t r = ::read(fd, p + got, n - got);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) {
      *eof = (r == 0 && got == 0);
      return false;
    }
    got += static_cast<std::size_t>(r);
  }
  return true;
}

// The errno of the last failed write_all (0: it wrote nothing and gave none), for the message.
int g_write_errno = 0;

bool write_all(int fd, const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      g_write_errno = w < 0 ? errno : 0;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

bool reply(char op, const std::vector<std::uint8_t>& body) {
  std::uint8_t head[5];
  head[0] = static_cast<std::uint8_t>(op);
  le::put_u32(head + 1, static_cast<std::uint32_t>(body.size()));
  return write_all(1, head, 5) && write_all(1, body.data(), body.size());
}

bool reply_text(char op, const std::string& s) { return reply(op, std::vector<std::uint8_t>(s.begin(), s.end())); }

void put_f64(std::vector<std::uint8_t>& b, double v) {
  const std::size_t at = b.size();
  b.resize(at + 8);
  le::put_f64(b.data() + at, v);
}

void put_u32(std::vector<std::uint8_t>& b, std::uint32_t v) {
  const std::size_t at = b.size();
  b.resize(at + 4);
  le::put_u32(b.data() + at, v);
}

struct Served {
  std::string cmap;  // the file this map came from
  FittedMap fitted;
  const Env* env() const { return fitted.env ? &*fitted.env : nullptr; }
};

// Loads `cmap` with the environment `env_name` (the map's own when empty) into `out`, or an Error
// saying what is wrong. The same steps as load_fitted_map, with the message returned instead of
// printed: a refused reload goes back to the client, not to stderr.
Status load(const std::string& cmap, const std::string& env_name, Served& out) {
  using namespace estimation;
  out.cmap = cmap;
  out.fitted.map = CommMap::create(ModelConfig{});
  if (Status s = load_map_file(cmap, *out.fitted.map, out.fitted.meta); !s) return s.error();
  if (!out.fitted.map->ready()) return Error{cmap + ": the map holds no posterior (never fitted)"};
  const std::string use_env = env_name.empty() ? out.fitted.meta.env : env_name;
  if (use_env.empty()) {
    if (out.fitted.map->config().mean == MeanKind::kMapAware)
      return Error{cmap + " uses the map-aware mean: give --env to count walls"};
    return Done{};
  }
  auto env = load_env(use_env);
  if (!env) {
    // On stderr as before, while a refused reload tells the client only that it was refused.
    std::fprintf(stderr, "commap-map: %s\n", env.error().message.c_str());
    // Its kind passed on when the name was an argument (an unknown --env name: bad usage, exit 2,
    // as every other tool); the environment the map itself records is the file's, bad input.
    return Error{"--env " + use_env + ": cannot be loaded (the message above says why)",
                 env_name.empty() ? Error::Kind::kBadInput : env.error().kind};
  }
  out.fitted.env = std::move(env).value();
  warn_if_other_env(cmap, out.fitted.meta, *out.fitted.env);
  out.fitted.pieces = attach_wall_pieces(*out.fitted.env, *out.fitted.map);
  return Done{};
}

// What requests to `s` may ask: positions within the environment's bounds, else the map's
// recorded ones; a grid only with an environment.
proto::Scope scope_of(const Served& s) {
  proto::Scope scope;
  const double* b = s.env() != nullptr ? s.env()->bounds : s.fitted.meta.has_bounds ? s.fitted.meta.bounds : nullptr;
  if (b != nullptr) scope.bounds = std::array<double, 4>{b[0], b[1], b[2], b[3]};
  scope.has_env = s.env() != nullptr;
  return scope;
}

std::uint16_t walls_of(const Served& s, Vec2 a, Vec2 b) {
  if (s.env() == nullptr) return 0;
  return static_cast<std::uint16_t>(std::min(planning::grid_wall_count(s.env()->map.grid, a, b), 65535));
}

// Under the reciprocal kernel the whole model is symmetric: f(a, b) = f(b, a) by the kernel's
// construction, the mean's path loss and walls (the reverse keeps the forward's count) do not
// depend on the direction, and its wall pieces are walked from the same end either way
// (planning/wall_pieces.cpp). Then P(link both ways) is one event (link_score.hpp) and the
// reverse predictions, half the work, are not needed. The claim is checked on the first pairs
// of every part; any that differ make the part compute every reverse.
constexpr std::size_t kSymmetryCheckPairs = 16;

bool symmetric_on_sample(const Served& s, const estimation::LocationPair* q, const double* m1, const double* v1,
                         std::size_t n) {
  if (s.fitted.map->config().kernel != estimation::KernelKind::kReciprocal) return false;
  const std::size_t k = std::min(n, kSymmetryCheckPairs);
  std::vector<estimation::LocationPair> r(k);
  for (std::size_t i = 0; i < k; ++i) r[i] = {q[i].dst, q[i].src, q[i].walls};
  std::vector<double> m2(k), v2(k);
  s.fitted.map->predict(r, m2, v2);
  for (std::size_t i = 0; i < k; ++i)
    if (!tools::same_prediction(m1[i], v1[i], m2[i], v2[i])) return false;
  return true;
}

// Walls, then the forward and (unless the model is symmetric) the reverse prediction of
// q[begin, end): one half of a request, run on its own thread (pairs are independent;
// predict() is const and keeps its scratch on the stack). The reverse pair keeps the walls.
void predict_part(const Served& s, std::vector<estimation::LocationPair>& q, std::size_t begin, std::size_t end,
                  std::vector<double>& m1, std::vector<double>& v1, std::vector<double>& m2, std::vector<double>& v2) {
  const std::size_t n = end - begin;
  for (std::size_t i = begin; i < end; ++i) q[i].walls = walls_of(s, q[i].src, q[i].dst);
  s.fitted.map->predict(std::span(q).subspan(begin, n), std::span(m1).subspan(begin, n), std::span(v1).subspan(begin, n));
  if (symmetric_on_sample(s, q.data() + begin, m1.data() + begin, v1.data() + begin, n)) {
    std::copy(m1.begin() + static_cast<std::ptrdiff_t>(begin), m1.begin() + static_cast<std::ptrdiff_t>(end),
              m2.begin() + static_cast<std::ptrdiff_t>(begin));
    std::copy(v1.begin() + static_cast<std::ptrdiff_t>(begin), v1.begin() + static_cast<std::ptrdiff_t>(end),
              v2.begin() + static_cast<std::ptrdiff_t>(begin));
    return;
  }
  std::vector<estimation::LocationPair> r(n);
  for (std::size_t i = begin; i < end; ++i) r[i - begin] = {q[i].dst, q[i].src, q[i].walls};
  s.fitted.map->predict(r, std::span(m2).subspan(begin, n), std::span(v2).subspan(begin, n));
}

// 'P' (decoded and checked by serve_protocol) -> u32 n, n x (mean_dbm, std_db, p_link).
bool serve_predict(const Served& s, proto::PredictRequest&& req) {
  std::vector<estimation::LocationPair> q = std::move(req.pairs);
  const std::uint32_t n = static_cast<std::uint32_t>(q.size());
  const bool with_noise = req.with_noise;
  const double threshold = req.threshold;
  std::vector<double> m1(n), v1(n), m2(n), v2(n);
  // Two halves on two threads; a small request is not worth a thread.
  if (n < 256) {
    predict_part(s, q, 0, n, m1, v1, m2, v2);
  } else {
    std::thread t([&] { predict_part(s, q, n / 2, n, m1, v1, m2, v2); });
    predict_part(s, q, 0, n / 2, m1, v1, m2, v2);
    t.join();
  }
  const double noise = with_noise ? s.fitted.map->hyper().noise_var : 0.0;
  std::vector<std::uint8_t> out;
  out.reserve(4 + 24ull * n);
  put_u32(out, n);
  for (std::uint32_t i = 0; i < n; ++i) {
    put_f64(out, m1[i]);
    put_f64(out, std::sqrt(v1[i] + noise));
    put_f64(out, tools::link_probability_both_ways(m1[i], v1[i] + noise, m2[i], v2[i] + noise, threshold));
  }
  return reply('P', out);
}

// Below this forward probability the grid does not ask the reverse: P(link) is at most the
// forward probability, so the cell's percentage rounds to 0 whatever the reverse says, and the
// reverse predictions are a whole second pass over the map.
constexpr double kGridReverseBelow = 1e-3;

// One half of a grid (cells [begin, end) of `cells`): walls, forward predictions, and (unless
// the model is symmetric) the reverse where it can change the cell's percentage. Runs on its
// own thread.
void grid_part(const Served& s, Vec2 src, const std::vector<std::size_t>& cells, std::size_t begin, std::size_t end,
               double noise, double threshold, std::vector<float>& vals) {
  const auto& g = s.env()->map.grid;
  const std::size_t n = end - begin, w = static_cast<std::size_t>(g.width());
  std::vector<estimation::LocationPair> q(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t c = cells[begin + i];
    const Vec2 p = g.centre_of({static_cast<int>(c % w), static_cast<int>(c / w)});
    q[i] = {src, p, walls_of(s, src, p)};
  }
  std::vector<double> m1(n), v1(n);
  s.fitted.map->predict(q, m1, v1);
  const bool symmetric = symmetric_on_sample(s, q.data(), m1.data(), v1.data(), n);
  std::vector<estimation::LocationPair> r;
  std::vector<std::size_t> back;
  for (std::size_t i = 0; i < n && !symmetric; ++i)
    if (tools::probability_above(m1[i], v1[i] + noise, threshold) >= kGridReverseBelow) {
      r.push_back({q[i].dst, q[i].src, q[i].walls});
      back.push_back(i);
    }
  std::vector<double> m2(r.size()), v2(r.size());
  s.fitted.map->predict(r, m2, v2);
  for (std::size_t i = 0; i < n; ++i) {
    float* v = &vals[3 * cells[begin + i]];
    v[0] = static_cast<float>(m1[i]);
    v[1] = static_cast<float>(std::sqrt(v1[i] + noise));
    v[2] = static_cast<float>(tools::probability_above(m1[i], v1[i] + noise, threshold));
  }
  for (std::size_t k = 0; k < back.size(); ++k) {
    const std::size_t i = back[k];
    vals[3 * cells[begin + i] + 2] = static_cast<float>(
        tools::link_probability_both_ways(m1[i], v1[i] + noise, m2[k], v2[k] + noise, threshold));
  }
}

// 'G' (decoded and checked by serve_protocol: there is an environment and the source lies in
//      it) -> u32 width, u32 height, f64 origin x, y, resolution, then per cell (row-major from
//      the bottom row, as nav_msgs/OccupancyGrid) f32 mean_dbm, f32 std_db, f32 p_link; NaN for
//      cells that are not free. The cells and walls are those commap-map render draws. p_link
//      is P(link both ways), except where the forward probability alone is below
//      kGridReverseBelow: there it is that (an upper bound).
bool serve_grid(const Served& s, const proto::GridRequest& req) {
  const Vec2 src = req.source;
  const bool with_noise = req.with_noise;
  const double threshold = req.threshold;
  const auto& g = s.env()->map.grid;
  std::vector<std::size_t> cells;
  for (int row = 0; row < g.height(); ++row)
    for (int col = 0; col < g.width(); ++col)
      if (g.is_free({col, row})) cells.push_back(g.index({col, row}));
  const double noise = with_noise ? s.fitted.map->hyper().noise_var : 0.0;
  const std::size_t total = g.cells().size(), half = cells.size() / 2;
  std::vector<float> vals(3 * total, NAN);
  // Two halves on two threads (walls and predictions are independent per cell; predict() is
  // const): 800 x 300 cells within the ROS grid's 0.5 s on a 2-core laptop.
  std::thread t([&] { grid_part(s, src, cells, half, cells.size(), noise, threshold, vals); });
  grid_part(s, src, cells, 0, half, noise, threshold, vals);
  t.join();
  std::vector<std::uint8_t> out;
  out.reserve(32 + 12 * total);
  put_u32(out, static_cast<std::uint32_t>(g.width()));
  put_u32(out, static_cast<std::uint32_t>(g.height()));
  put_f64(out, g.origin().x);
  put_f64(out, g.origin().y);
  put_f64(out, g.resolution());
  const std::size_t at = out.size();
  out.resize(at + 12 * total);
  for (std::size_t i = 0; i < vals.size(); ++i) {
    std::uint32_t bits;
    std::memcpy(&bits, &vals[i], 4);
    le::put_u32(out.data() + at + 4 * i, bits);
  }
  return reply('G', out);
}

// 'I': a text line: key=value pairs the client logs and checks.
bool serve_info(const Served& s) {
  char msg[600];
  const auto& m = *s.fitted.map;
  const Env* e = s.env();
  std::snprintf(msg, sizeof msg, "map=%s env=%s readings=%zu inducing=%d noise_sd_db=%.6g width=%d height=%d resolution=%.9g origin_x=%.9g origin_y=%.9g",
                s.cmap.c_str(), e ? e->yaml.c_str() : "", m.store().size(), m.inducing_count(),
                std::sqrt(m.hyper().noise_var), e ? e->map.grid.width() : 0, e ? e->map.grid.height() : 0,
                e ? e->map.grid.resolution() : 0.0, e ? e->map.grid.origin().x : 0.0, e ? e->map.grid.origin().y : 0.0);
  return reply_text('I', msg);
}

}  // namespace

int run_serve(const std::string& cmap, const std::string& env_name) {
  // Held by pointer and swapped whole: the wall pieces point into their own environment's grid,
  // so a map and its environment must never be moved apart.
  auto current = std::make_unique<Served>();
  if (const Status st = load(cmap, env_name, *current); !st) {
    std::fprintf(stderr, "commap-map: %s\n", st.error().message.c_str());
    return tools::exit_status(st.error());
  }
  // A client that goes away must end this process with an error, not a signal.
  std::signal(SIGPIPE, SIG_IGN);
  std::vector<std::uint8_t> payload;
  for (;;) {
    std::uint8_t head[5];
    bool eof = false;
    if (!read_all(0, head, 5, &eof)) {
      if (eof) return 0;  // the client closed the stream: done
      std::fprintf(stderr, "commap-map: serve: standard input ended inside a request header\n");
      return 1;
    }
    const Result<proto::Header> h = proto::decode_header(head);
    if (!h) {
      std::fprintf(stderr, "commap-map: serve: %s\n", h.error().message.c_str());
      return 1;
    }
    const std::uint32_t len = h.value().length;
    payload.resize(len);
    if (len > 0 && !read_all(0, payload.data(), len, &eof)) {
      std::fprintf(stderr, "commap-map: serve: standard input ended inside a request\n");
      return 1;
    }
    Result<proto::Request> req = proto::decode_request(h.value().op, payload, scope_of(*current));
    bool ok = true;
    if (!req) {
      ok = reply_text('E', req.error().message);
    } else if (auto* p = std::get_if<proto::PredictRequest>(&req.value())) {
      ok = serve_predict(*current, std::move(*p));
    } else if (const auto* g = std::get_if<proto::GridRequest>(&req.value())) {
      ok = serve_grid(*current, *g);
    } else if (std::holds_alternative<proto::InfoRequest>(req.value())) {
      ok = serve_info(*current);
    } else {
      // Reload: the named file (or the same one); a bad file keeps the map served.
      const std::string& named = std::get<proto::ReloadRequest>(req.value()).path;
      const std::string path = named.empty() ? current->cmap : named;
      auto next = std::make_unique<Served>();
      if (const Status st = load(path, env_name, *next); st) {
        current = std::move(next);
        ok = serve_info(*current);
      } else {
        ok = reply_text('E', "reload refused, the previous map is still served: " + st.error().message);
      }
    }
    if (!ok) {
      std::fprintf(stderr, "commap-map: serve: standard output: write failed%s\n",
                   g_write_errno != 0 ? (" (" + errno_text(g_write_errno) + ")").c_str() : "");
      return 1;
    }
  }
}

}  // namespace commap::map_tool
