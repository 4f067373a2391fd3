// StationReader: request, bounded receive loop, parse, map to robot ids.
#include "hal/nl80211/station_reader.hpp"

#include <algorithm>
#include <cerrno>

#include "hal/nl80211/requests.hpp"

namespace commap::hal::nl {

const char* describe(ReaderError e) {
  switch (e) {
    case ReaderError::kNone: return "no error";
    case ReaderError::kSend: return "send failed";
    case ReaderError::kTimeout: return "no complete reply within the time budget";
    case ReaderError::kRecv: return "recv failed";
    case ReaderError::kTruncated: return "reply datagram larger than the receive buffer";
    case ReaderError::kKernel: return "the kernel answered with an error";
    case ReaderError::kMalformed: return "malformed reply";
  }
  return "unknown error";
}

StationReader::StationReader(NetlinkTransport& transport, const Clock& clock,
                             const PeerTable& peers, const StationReaderConfig& config)
    : transport_(transport), clock_(clock), peers_(peers), config_(config) {}

std::optional<std::size_t> StationReader::fail(ReaderError e, int err) {
  ++counters_.failures;
  last_error_ = e;
  last_errno_ = err;
  return std::nullopt;
}

std::optional<std::size_t> StationReader::exchange(std::size_t request_len, std::uint32_t seq,
                                                   std::span<StationInfo> out) {
  last_error_ = ReaderError::kNone;
  last_errno_ = 0;
  if (request_len == 0) return fail(ReaderError::kSend, EMSGSIZE);
  if (const int err = transport_.send({request_.data(), request_len}); err != 0) {
    ++counters_.send_errors;
    return fail(ReaderError::kSend, err);
  }
  parser_.begin(config_.family, seq);
  const Nanos deadline = clock_.now() + config_.budget;
  std::size_t n = 0;
  for (;;) {
    const Nanos left = deadline - clock_.now();
    if (left <= 0) {
      ++counters_.timeouts;
      return fail(ReaderError::kTimeout, ETIMEDOUT);
    }
    const RecvResult r = transport_.recv(recv_buf_, left);
    if (r.status == RecvResult::Status::kTimeout) {
      ++counters_.timeouts;
      return fail(ReaderError::kTimeout, ETIMEDOUT);
    }
    if (r.status == RecvResult::Status::kError) {
      ++counters_.recv_errors;
      return fail(ReaderError::kRecv, r.error);
    }
    const std::span<const std::uint8_t> chunk(recv_buf_.data(), r.size);
    if (observer_) observer_->on_chunk(chunk);
    if (r.status == RecvResult::Status::kTruncated) {
      ++counters_.truncated_datagrams;
      return fail(ReaderError::kTruncated, EMSGSIZE);
    }
    const FeedResult f = parser_.feed(chunk, out, n);
    switch (f.state) {
      case DumpState::kMore: continue;
      case DumpState::kDone: return n;
      case DumpState::kKernelError:
        ++counters_.kernel_errors;
        return fail(ReaderError::kKernel, f.error);
      case DumpState::kMalformed:
        ++counters_.malformed;
        last_problem_ = f.report;
        return fail(ReaderError::kMalformed, EBADMSG);
    }
  }
}

std::optional<std::size_t> StationReader::poll_stations(std::span<StationInfo> out) {
  ++counters_.polls;
  const std::uint32_t seq = seq_++;
  const std::size_t len = build_station_dump(request_, config_.family, seq, config_.ifindex);
  return exchange(len, seq, out);
}

std::optional<StationInfo> StationReader::query_station(const MacAddress& mac) {
  ++counters_.queries;
  const std::uint32_t seq = seq_++;
  const std::size_t len = build_station_get(request_, config_.family, seq, config_.ifindex, mac);
  const auto n = exchange(len, seq, std::span<StationInfo>(scratch_.data(), 1));
  if (!n || *n == 0 || scratch_[0].mac != mac) return std::nullopt;
  return scratch_[0];
}

RssiReading StationReader::to_reading(const StationInfo& s, Nanos now) const {
  RssiReading r;
  r.mac = s.mac;
  r.robot_id = peers_.robot_of(s.mac);
  r.signal_dbm = *s.signal_dbm;
  if (s.signal_avg_dbm) r.signal_avg_dbm = *s.signal_avg_dbm;
  r.age = s.inactive_ms ? static_cast<Nanos>(*s.inactive_ms) * kNanosPerMilli : 0;
  r.stamp = now;
  return r;
}

std::optional<std::size_t> StationReader::poll(std::span<RssiReading> out) {
  const auto n = poll_stations(scratch_);
  if (!n) return std::nullopt;
  const Nanos now = clock_.now();
  std::size_t k = 0;
  for (std::size_t i = 0; i < *n && k < out.size(); ++i)
    if (scratch_[i].signal_dbm) out[k++] = to_reading(scratch_[i], now);
  return k;
}

std::optional<RssiReading> StationReader::query(const MacAddress& mac) {
  const auto s = query_station(mac);
  if (!s || !s->signal_dbm) return std::nullopt;
  return to_reading(*s, clock_.now());
}

RssiSourceDrops StationReader::drops() const {
  // Netlink replies: a datagram longer than the buffer, or one that did not parse, is dropped
  // with the whole request (the table stays as it was); a failed send or receive drops it too.
  RssiSourceDrops d;
  const std::uint64_t asked = counters_.polls + counters_.queries;
  d.accepted = asked > counters_.failures ? asked - counters_.failures : 0;
  d.truncated = counters_.truncated_datagrams;
  d.malformed = counters_.malformed;
  d.errors = counters_.recv_errors + counters_.send_errors;
  return d;
}

FamilyReply resolve_nl80211_family(NetlinkTransport& transport, const Clock& clock, Nanos budget,
                                   std::span<std::uint8_t> buf, ChunkObserver* observer) {
  FamilyReply fail;
  fail.status = FamilyReply::Status::kMalformed;
  constexpr std::uint32_t kSeq = 1;
  std::array<std::uint8_t, kMaxRequestBytes> req{};
  const std::size_t len = build_get_family(req, kSeq);
  if (const int err = transport.send({req.data(), len}); err != 0) {
    fail.error = err;
    return fail;
  }
  const Nanos deadline = clock.now() + budget;
  for (;;) {
    const Nanos left = deadline - clock.now();
    if (left <= 0) {
      fail.error = ETIMEDOUT;
      return fail;
    }
    const RecvResult r = transport.recv(buf, left);
    if (r.status == RecvResult::Status::kTimeout) {
      fail.error = ETIMEDOUT;
      return fail;
    }
    if (r.status != RecvResult::Status::kData) {
      fail.error = r.status == RecvResult::Status::kError ? r.error : EMSGSIZE;
      return fail;
    }
    const std::span<const std::uint8_t> chunk(buf.data(), r.size);
    if (observer) observer->on_chunk(chunk);
    FamilyReply fr = parse_family_reply(chunk, kSeq);
    if (fr.status == FamilyReply::Status::kNoReply) continue;  // nothing for us in this datagram
    return fr;
  }
}

}  // namespace commap::hal::nl
