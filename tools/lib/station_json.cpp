// JSON line formatting of a station into a caller buffer (std::to_chars: no locale, no heap).
#include "tools/lib/station_json.hpp"

#include <charconv>
#include <cstring>

namespace commap::tools {

using namespace commap::hal;
using namespace commap::hal::nl;
namespace {
class Appender {
 public:
  explicit Appender(std::span<char> out) : out_(out) {}
  void str(const char* s) {
    const std::size_t k = std::strlen(s);
    if (!ok_ || k >= out_.size() - pos_) {
      ok_ = false;
      return;
    }
    std::memcpy(out_.data() + pos_, s, k);
    pos_ += k;
  }
  void num(long long v) {
    if (!ok_) return;
    const auto r = std::to_chars(out_.data() + pos_, out_.data() + out_.size(), v);
    if (r.ec != std::errc{} || r.ptr == out_.data() + out_.size()) {
      ok_ = false;
      return;
    }
    pos_ = static_cast<std::size_t>(r.ptr - out_.data());
  }
  std::size_t finish() {
    if (!ok_) {
      out_[0] = '\0';
      return 0;
    }
    out_[pos_] = '\0';
    return pos_;
  }

 private:
  std::span<char> out_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};
}  // namespace

std::size_t format_station_json(const StationInfo& s, const PeerTable* peers, std::span<char> out) {
  if (out.empty()) return 0;
  char mac[18];
  format_mac(s.mac, mac);
  Appender a(out);
  a.str("{\"mac\":\"");
  a.str(mac);
  a.str("\"");
  if (peers) {
    const int id = peers->robot_of(s.mac);
    if (id != kUnknownRobot) {
      a.str(",\"robot_id\":");
      a.num(id);
    }
  }
  a.str(",\"signal_dbm\":");
  if (s.signal_dbm) a.num(*s.signal_dbm);
  else a.str("null");
  if (s.signal_avg_dbm) {
    a.str(",\"signal_avg_dbm\":");
    a.num(*s.signal_avg_dbm);
  }
  if (s.inactive_ms) {
    a.str(",\"inactive_ms\":");
    a.num(*s.inactive_ms);
  }
  a.str("}");
  return a.finish();
}

}  // namespace commap::tools
