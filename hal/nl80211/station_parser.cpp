// nl80211 station reply parsing: message framing, the STA_INFO nest, the family reply.
#include "hal/nl80211/station_parser.hpp"

#include <linux/genetlink.h>
#include <linux/netlink.h>
#include <linux/nl80211.h>

#include <cerrno>

#include "hal/nl80211/attribute_reader.hpp"

namespace commap::hal::nl {
namespace {

ProblemReport report_of(Problem p, std::size_t offset, std::size_t claimed, std::size_t available) {
  return ProblemReport{p, offset, claimed, available};
}

// The positive errno of an NLMSG_ERROR / NLMSG_DONE value. Linux errnos are 1..4095; anything
// else (INT32_MIN, whose negation overflows, or a positive value) is reported as EPROTO.
int positive_errno(std::int32_t e) {
  const std::int64_t v = -static_cast<std::int64_t>(e);
  return (v >= 1 && v <= 4095) ? static_cast<int>(v) : EPROTO;
}

FeedResult malformed(const ProblemReport& r) {
  FeedResult f;
  f.state = DumpState::kMalformed;
  f.report = r;
  return f;
}

// Reads an integer attribute whose payload must be exactly sizeof(T) bytes.
template <typename T>
bool read_exact(const Attribute& a, T& v, NetlinkCounters& c, ProblemReport& r) {
  if (a.payload.size() != sizeof(T)) {
    ++c.bad_attributes;
    r = report_of(Problem::kBadAttributeSize, a.offset, a.payload.size(), sizeof(T));
    return false;
  }
  v = load<T>(a.payload.data());
  return true;
}

bool attribute_walk_failed(const AttributeReader& rd, NetlinkCounters& c, ProblemReport& r) {
  if (!rd.failed()) return false;
  ++c.bad_lengths;
  r = report_of(Problem::kBadAttributeLength, rd.error_offset(), rd.error_length(),
                rd.error_remaining());
  return true;
}

bool parse_sta_info(const Attribute& nest, StationInfo& s, NetlinkCounters& c, ProblemReport& r) {
  AttributeReader rd(nest.payload, nest.offset + kNlAttrHdrLen);
  Attribute a;
  bool have_rx64 = false;
  bool have_tx64 = false;
  while (rd.next(a)) {
    std::uint32_t u32 = 0;
    std::uint64_t u64 = 0;
    std::uint8_t u8 = 0;
    switch (a.type) {
      case NL80211_STA_INFO_INACTIVE_TIME:
        if (!read_exact(a, u32, c, r)) return false;
        s.inactive_ms = u32;
        break;
      case NL80211_STA_INFO_RX_BYTES:
        if (!read_exact(a, u32, c, r)) return false;
        if (!have_rx64) s.rx_bytes = u32;
        break;
      case NL80211_STA_INFO_TX_BYTES:
        if (!read_exact(a, u32, c, r)) return false;
        if (!have_tx64) s.tx_bytes = u32;
        break;
      case NL80211_STA_INFO_RX_BYTES64:
        if (!read_exact(a, u64, c, r)) return false;
        s.rx_bytes = u64;
        have_rx64 = true;
        break;
      case NL80211_STA_INFO_TX_BYTES64:
        if (!read_exact(a, u64, c, r)) return false;
        s.tx_bytes = u64;
        have_tx64 = true;
        break;
      case NL80211_STA_INFO_SIGNAL:
        if (!read_exact(a, u8, c, r)) return false;
        s.signal_dbm = usable_signal(static_cast<std::int8_t>(u8));
        if (!s.signal_dbm) ++c.no_signal;
        break;
      case NL80211_STA_INFO_SIGNAL_AVG:
        if (!read_exact(a, u8, c, r)) return false;
        s.signal_avg_dbm = usable_signal(static_cast<std::int8_t>(u8));
        if (!s.signal_avg_dbm) ++c.no_signal;
        break;
      case NL80211_STA_INFO_RX_PACKETS:
        if (!read_exact(a, u32, c, r)) return false;
        s.rx_packets = u32;
        break;
      case NL80211_STA_INFO_TX_PACKETS:
        if (!read_exact(a, u32, c, r)) return false;
        s.tx_packets = u32;
        break;
      case NL80211_STA_INFO_TX_RETRIES:
        if (!read_exact(a, u32, c, r)) return false;
        s.tx_retries = u32;
        break;
      case NL80211_STA_INFO_TX_FAILED:
        if (!read_exact(a, u32, c, r)) return false;
        s.tx_failed = u32;
        break;
      case NL80211_STA_INFO_PAD:
        break;  // alignment filler before 64-bit values
      default:
        if (a.type > NL80211_STA_INFO_MAX) ++c.unknown_attributes;
        else ++c.skipped_attributes;
        break;
    }
  }
  return !attribute_walk_failed(rd, c, r);
}

}  // namespace

const char* describe(Problem p) {
  switch (p) {
    case Problem::kNone: return "no problem";
    case Problem::kTruncatedHeader: return "truncated netlink header";
    case Problem::kTruncatedMessage: return "netlink message longer than the bytes that remain";
    case Problem::kBadMessageLength: return "netlink message length under the 16-byte header";
    case Problem::kBadAttributeLength: return "attribute length out of bounds";
    case Problem::kBadAttributeSize: return "attribute payload of the wrong size";
    case Problem::kTruncatedPayload: return "message too short for its fixed header";
    case Problem::kOverrun: return "NLMSG_OVERRUN: the kernel dropped part of the reply";
  }
  return "unknown problem";
}

StationParse parse_station_attributes(std::span<const std::uint8_t> attrs, std::size_t base_offset,
                                      StationInfo& s, NetlinkCounters& c, ProblemReport& r) {
  s = StationInfo{};
  bool have_mac = false;
  AttributeReader rd(attrs, base_offset);
  Attribute a;
  while (rd.next(a)) {
    std::uint32_t u32 = 0;
    switch (a.type) {
      case NL80211_ATTR_IFINDEX:
        if (!read_exact(a, u32, c, r)) return StationParse::kMalformed;
        s.ifindex = u32;
        break;
      case NL80211_ATTR_GENERATION:
        if (!read_exact(a, u32, c, r)) return StationParse::kMalformed;
        s.generation = u32;
        break;
      case NL80211_ATTR_MAC:
        if (a.payload.size() != s.mac.size()) {
          ++c.bad_attributes;
          r = report_of(Problem::kBadAttributeSize, a.offset, a.payload.size(), s.mac.size());
          return StationParse::kMalformed;
        }
        for (std::size_t i = 0; i < s.mac.size(); ++i) s.mac[i] = a.payload[i];
        have_mac = true;
        break;
      case NL80211_ATTR_STA_INFO:
        if (!parse_sta_info(a, s, c, r)) return StationParse::kMalformed;
        break;
      default:
        if (a.type > NL80211_ATTR_MAX) ++c.unknown_attributes;
        else ++c.skipped_attributes;
        break;
    }
  }
  if (attribute_walk_failed(rd, c, r)) return StationParse::kMalformed;
  if (!have_mac) {
    ++c.missing_mac;
    return StationParse::kNoMac;
  }
  return StationParse::kOk;
}

void StationDumpParser::begin(std::optional<std::uint16_t> family,
                              std::optional<std::uint32_t> seq) {
  family_ = family;
  seq_ = seq;
}

FeedResult StationDumpParser::feed(std::span<const std::uint8_t> chunk, std::span<StationInfo> out,
                                   std::size_t& n) {
  ++counters_.chunks;
  std::size_t pos = 0;
  while (pos < chunk.size()) {
    const std::size_t remaining = chunk.size() - pos;
    if (remaining < kNlMsgHdrLen) {
      ++counters_.truncated;
      return malformed(report_of(Problem::kTruncatedHeader, pos, remaining, kNlMsgHdrLen));
    }
    const std::uint8_t* p = chunk.data() + pos;
    const std::size_t len = load<std::uint32_t>(p);
    const std::uint16_t type = load<std::uint16_t>(p + 4);
    const std::uint16_t flags = load<std::uint16_t>(p + 6);
    const std::uint32_t seq = load<std::uint32_t>(p + 8);
    if (len < kNlMsgHdrLen) {
      ++counters_.bad_lengths;
      return malformed(report_of(Problem::kBadMessageLength, pos, len, remaining));
    }
    if (len > remaining) {
      ++counters_.truncated;
      return malformed(report_of(Problem::kTruncatedMessage, pos, len, remaining));
    }
    ++counters_.messages;
    const std::size_t body_offset = pos + kNlMsgHdrLen;
    const std::span<const std::uint8_t> body = chunk.subspan(body_offset, len - kNlMsgHdrLen);
    const std::size_t here = pos;
    const std::size_t step = align4(len);
    pos = step < remaining ? pos + step : chunk.size();

    if (seq_ && seq != *seq_) {
      ++counters_.foreign;
      continue;
    }
    switch (type) {
      case NLMSG_NOOP:
        continue;
      case NLMSG_OVERRUN:
        return malformed(report_of(Problem::kOverrun, here, len, 0));
      case NLMSG_ERROR: {
        if (body.size() < 4) {
          ++counters_.truncated;
          return malformed(report_of(Problem::kTruncatedPayload, here, body.size(), 4));
        }
        const std::int32_t err = load<std::int32_t>(body.data());
        FeedResult f;
        if (err == 0) {
          ++counters_.acks;
          ++counters_.dumps_done;
          f.state = DumpState::kDone;
        } else {
          ++counters_.error_replies;
          f.state = DumpState::kKernelError;
          f.error = positive_errno(err);
        }
        return f;
      }
      case NLMSG_DONE: {
        FeedResult f;
        // Since Linux 4.x a dump that fails part-way reports the errno in NLMSG_DONE.
        if (body.size() >= 4 && load<std::int32_t>(body.data()) < 0) {
          ++counters_.error_replies;
          f.state = DumpState::kKernelError;
          f.error = positive_errno(load<std::int32_t>(body.data()));
          return f;
        }
        ++counters_.dumps_done;
        f.state = DumpState::kDone;
        return f;
      }
      default:
        break;
    }
    if (type < NLMSG_MIN_TYPE) {  // other reserved control messages
      ++counters_.foreign;
      continue;
    }
    if (!family_ && type != GENL_ID_CTRL) family_ = type;  // replay: take the id as found
    if (!family_ || type != *family_) {
      ++counters_.foreign;
      continue;
    }
    if (body.size() < kGenlHdrLen) {
      ++counters_.truncated;
      return malformed(report_of(Problem::kTruncatedPayload, here, body.size(), kGenlHdrLen));
    }
    if (body[0] != NL80211_CMD_NEW_STATION) {
      ++counters_.foreign;
      continue;
    }
    StationInfo st;
    ProblemReport r;
    const StationParse sp = parse_station_attributes(
        body.subspan(kGenlHdrLen), body_offset + kGenlHdrLen, st, counters_, r);
    if (sp == StationParse::kMalformed) return malformed(r);
    if (sp == StationParse::kOk) {
      if (n < out.size()) {
        out[n++] = st;
        ++counters_.stations;
      } else {
        ++counters_.overflow;
      }
    }
    if ((flags & NLM_F_MULTI) == 0) {  // a one-station answer is complete by itself
      ++counters_.dumps_done;
      FeedResult f;
      f.state = DumpState::kDone;
      return f;
    }
  }
  return FeedResult{};
}

FamilyReply parse_family_reply(std::span<const std::uint8_t> chunk,
                               std::optional<std::uint32_t> seq) {
  FamilyReply fr;
  std::size_t pos = 0;
  while (pos < chunk.size()) {
    const std::size_t remaining = chunk.size() - pos;
    if (remaining < kNlMsgHdrLen) {
      fr.report = report_of(Problem::kTruncatedHeader, pos, remaining, kNlMsgHdrLen);
      return fr;
    }
    const std::uint8_t* p = chunk.data() + pos;
    const std::size_t len = load<std::uint32_t>(p);
    const std::uint16_t type = load<std::uint16_t>(p + 4);
    const std::uint32_t mseq = load<std::uint32_t>(p + 8);
    if (len < kNlMsgHdrLen) {
      fr.report = report_of(Problem::kBadMessageLength, pos, len, remaining);
      return fr;
    }
    if (len > remaining) {
      fr.report = report_of(Problem::kTruncatedMessage, pos, len, remaining);
      return fr;
    }
    const std::size_t here = pos;
    const std::span<const std::uint8_t> body = chunk.subspan(pos + kNlMsgHdrLen, len - kNlMsgHdrLen);
    const std::size_t step = align4(len);
    pos = step < remaining ? pos + step : chunk.size();
    if (seq && mseq != *seq) continue;
    if (type == NLMSG_ERROR) {
      if (body.size() < 4) {
        fr.report = report_of(Problem::kTruncatedPayload, here, body.size(), 4);
        return fr;
      }
      const std::int32_t err = load<std::int32_t>(body.data());
      if (err == 0) continue;  // an ack; the answer itself is elsewhere
      fr.status = FamilyReply::Status::kKernelError;
      fr.error = positive_errno(err);
      return fr;
    }
    if (type != GENL_ID_CTRL) continue;
    if (body.size() < kGenlHdrLen) {
      fr.report = report_of(Problem::kTruncatedPayload, here, body.size(), kGenlHdrLen);
      return fr;
    }
    if (body[0] != CTRL_CMD_NEWFAMILY) continue;
    AttributeReader rd(body.subspan(kGenlHdrLen), here + kNlMsgHdrLen + kGenlHdrLen);
    Attribute a;
    bool found = false;
    std::uint16_t id = 0;
    NetlinkCounters scratch;
    while (rd.next(a)) {
      if (a.type == CTRL_ATTR_FAMILY_ID) {
        if (!read_exact(a, id, scratch, fr.report)) return fr;
        found = true;
      }
    }
    if (rd.failed()) {
      attribute_walk_failed(rd, scratch, fr.report);
      return fr;
    }
    fr.status = found ? FamilyReply::Status::kFound : FamilyReply::Status::kNoFamilyId;
    fr.family_id = id;
    return fr;
  }
  fr.status = FamilyReply::Status::kNoReply;
  return fr;
}

}  // namespace commap::hal::nl
