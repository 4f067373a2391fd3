// CSV parsing for readings and query pairs (see readings_csv.hpp for the accepted forms).
#include "tools/lib/readings_csv.hpp"

#include "common/physical_limits.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>

namespace commap::tools {

using namespace commap::estimation;
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> f;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == ',') { f.push_back(trim(line.substr(start, i - start))); start = i + 1; }
  }
  return f;
}

enum class Num { kOk, kNotNumber, kNotFinite };
Num parse_double(std::string_view s, double& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return Num::kNotNumber;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec == std::errc::result_out_of_range) return Num::kNotFinite;
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return Num::kNotNumber;
  return std::isfinite(v) ? Num::kOk : Num::kNotFinite;
}

// A header name as spreadsheets write it: "x_src" (quoted, RFC 4180) means x_src.
std::string_view unquoted(std::string_view s) {
  if (s.size() >= 2 && s.front() == '"' && s.back() == '"') return trim(s.substr(1, s.size() - 2));
  return s;
}

std::string shown(std::string_view s) {
  std::string out(s.substr(0, 40));
  for (char& c : out) if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
  return "'" + out + (s.size() > 40 ? "...'" : "'");
}

constexpr std::array<std::string_view, 5> kNames{"x_src", "y_src", "x_dst", "y_dst", "rssi_dbm"};

}  // namespace

CsvParse parse_csv(std::string_view text, CsvKind kind, std::size_t max_messages) {
  CsvParse out;
  std::size_t last_bad_line = 0;
  auto message = [&](std::size_t line, const std::string& what) {
    ++out.error_count;
    if (out.errors.size() < max_messages) out.errors.push_back("line " + std::to_string(line) + ": " + what);
  };
  auto error = [&](std::size_t line, const std::string& what) {  // an error of a row
    if (line != last_bad_line) { ++out.bad_rows; last_bad_line = line; }
    message(line, what);
  };
  // Column of each needed value; -1 = absent.
  int col[5] = {0, 1, 2, 3, -1};
  int robot_col = -1, seq_col = -1, truth_col = -1;
  std::size_t fields = 0;  // expected per row; 0 = not yet known
  bool header_done = false;
  std::size_t line_no = 0, pos = 0;
  // A UTF-8 byte order mark (what spreadsheet programs put before "x_src") is not part of the
  // first name.
  if (text.substr(0, 3) == "\xEF\xBB\xBF") pos = 3;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view raw = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::string_view line = trim(raw);
    if (line.empty()) { if (end == text.size()) break; continue; }
    auto f = split(line);
    if (!header_done) {
      header_done = true;
      double probe = 0.0;
      const bool numeric = parse_double(f[0], probe) != Num::kNotNumber;
      if (!numeric) for (auto& name : f) name = unquoted(name);
      if (kind == CsvKind::kReadings) {
        if (numeric) { error(line_no, "expected the header x_src,y_src,x_dst,y_dst,rssi_dbm, got a data row"); return out; }
        for (int& c : col) c = -1;
        for (std::size_t i = 0; i < f.size(); ++i) {
          for (std::size_t k = 0; k < kNames.size(); ++k) {
            if (f[i] != kNames[k]) continue;
            if (col[k] >= 0) { error(line_no, "column " + std::string(kNames[k]) + " appears twice"); return out; }
            col[k] = static_cast<int>(i);
          }
          if (f[i] == "truth_dbm") {
            if (truth_col >= 0) { error(line_no, "column truth_dbm appears twice"); return out; }
            truth_col = static_cast<int>(i);
          }
          if (f[i] == "robot") robot_col = static_cast<int>(i);
          if (f[i] == "seq") seq_col = static_cast<int>(i);
        }
        for (std::size_t k = 0; k < kNames.size(); ++k)
          if (col[k] < 0) { error(line_no, "header has no column " + std::string(kNames[k])); }
        if ((robot_col < 0) != (seq_col < 0)) error(line_no, "header has only one of robot and seq");
        if (!out.ok()) return out;
        fields = f.size();
        continue;
      }
      if (!numeric) {  // a header for pairs: the first four names must be the positions
        if (f.size() < 4) { error(line_no, "expected at least 4 columns x_src,y_src,x_dst,y_dst, got " + std::to_string(f.size())); return out; }
        for (std::size_t k = 0; k < 4; ++k)
          if (f[k] != kNames[k]) { error(line_no, "header column " + std::to_string(k + 1) + " is " + shown(f[k]) + ", expected " + std::string(kNames[k])); return out; }
        for (std::size_t i = 4; i < f.size(); ++i) {
          if (f[i] != "truth_dbm") continue;
          if (truth_col >= 0) { error(line_no, "column truth_dbm appears twice"); return out; }
          truth_col = static_cast<int>(i);
        }
        fields = f.size();
        continue;
      }
    }
    if (fields == 0) {
      if (f.size() < 4) { error(line_no, "expected at least 4 fields, got " + std::to_string(f.size())); continue; }
      fields = f.size();
    }
    if (f.size() != fields) { error(line_no, "expected " + std::to_string(fields) + " fields, got " + std::to_string(f.size())); continue; }
    double v[5] = {0, 0, 0, 0, 0};
    bool good = true;
    const int needed = kind == CsvKind::kReadings ? 5 : 4;
    for (int k = 0; k < needed; ++k) {
      const auto c = static_cast<std::size_t>(col[k]);
      const Num r = parse_double(f[c], v[k]);
      if (r == Num::kNotNumber) { error(line_no, std::string(kNames[static_cast<std::size_t>(k)]) + " (field " + std::to_string(c + 1) + ") " + shown(f[c]) + " is not a number"); good = false; }
      if (r == Num::kNotFinite) { error(line_no, std::string(kNames[static_cast<std::size_t>(k)]) + " (field " + std::to_string(c + 1) + ") " + shown(f[c]) + " is not finite"); good = false; }
    }
    // What a building and a radio can be (common/physical_limits.hpp): a reading of +20 dBm or
    // a position 1e308 m away is a broken file, and would break the fit.
    for (int k = 0; k < needed && good; ++k) {
      const auto c = static_cast<std::size_t>(col[k]);
      const bool is_rssi = k == 4;
      if (is_rssi ? rssi_in_range(v[k]) : coord_in_range(v[k])) continue;
      char lim[96];
      if (is_rssi) std::snprintf(lim, sizeof lim, "outside the physical range %g..%g dBm", kMinRssiDbm, kMaxRssiDbm);
      else std::snprintf(lim, sizeof lim, "outside +-%g m (not a position in a building)", kMaxCoordM);
      error(line_no, std::string(kNames[static_cast<std::size_t>(k)]) + " (field " + std::to_string(c + 1) + ") " + shown(f[c]) + " is " + lim);
      good = false;
    }
    CsvRow row;
    if (truth_col >= 0) {
      const auto c = static_cast<std::size_t>(truth_col);
      const Num r = parse_double(f[c], row.truth_dbm);
      if (r != Num::kOk) {
        error(line_no, "truth_dbm (field " + std::to_string(c + 1) + ") " + shown(f[c]) + (r == Num::kNotNumber ? " is not a number" : " is not finite"));
        good = false;
      } else if (!(row.truth_dbm >= kMinTruthDbm && row.truth_dbm <= kMaxTruthDbm)) {
        char lim[64];
        std::snprintf(lim, sizeof lim, " is outside %g..%g dBm", kMinTruthDbm, kMaxTruthDbm);
        error(line_no, "truth_dbm (field " + std::to_string(c + 1) + ") " + shown(f[c]) + lim);
        good = false;
      }
      row.has_truth = true;
    }
    if (robot_col >= 0) {
      unsigned long robot = 0, seq = 0;
      const auto rs = f[static_cast<std::size_t>(robot_col)], ss = f[static_cast<std::size_t>(seq_col)];
      const auto r1 = std::from_chars(rs.data(), rs.data() + rs.size(), robot);
      const auto r2 = std::from_chars(ss.data(), ss.data() + ss.size(), seq);
      if (r1.ec != std::errc() || r1.ptr != rs.data() + rs.size() || rs.empty() || robot > 65535) { error(line_no, "robot " + shown(rs) + " is not an integer 0..65535"); good = false; }
      if (r2.ec != std::errc() || r2.ptr != ss.data() + ss.size() || ss.empty() || seq > 4294967295UL) { error(line_no, "seq " + shown(ss) + " is not an integer 0..4294967295"); good = false; }
      row.has_id = true;
      row.robot = static_cast<std::uint16_t>(robot);
      row.seq = static_cast<std::uint32_t>(seq);
    }
    if (!good) continue;
    row.pair = {{v[0], v[1]}, {v[2], v[3]}, 0};
    row.rssi_dbm = v[4];
    row.line = line_no;
    out.rows.push_back(row);
  }
  // An error of the file, not of a row: it has none.
  if (kind == CsvKind::kReadings && !header_done) message(1, "empty file: expected the header x_src,y_src,x_dst,y_dst,rssi_dbm");
  return out;
}

}  // namespace commap::tools
