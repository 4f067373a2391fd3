// Request builders over NetlinkWriter.
#include "hal/nl80211/requests.hpp"

#include <linux/genetlink.h>
#include <linux/netlink.h>
#include <linux/nl80211.h>

#include "hal/nl80211/netlink_writer.hpp"

namespace commap::hal::nl {
namespace {
std::size_t finish(NetlinkWriter& w) {
  w.end_message();
  return w.ok() ? w.size() : 0;
}
}  // namespace

std::size_t build_get_family(std::span<std::uint8_t> buf, std::uint32_t seq) {
  NetlinkWriter w(buf);
  w.begin_message(GENL_ID_CTRL, NLM_F_REQUEST, seq);
  w.genl_header(CTRL_CMD_GETFAMILY, 1);
  w.put_string(CTRL_ATTR_FAMILY_NAME, NL80211_GENL_NAME);
  return finish(w);
}

std::size_t build_station_dump(std::span<std::uint8_t> buf, std::uint16_t family,
                               std::uint32_t seq, std::uint32_t ifindex) {
  NetlinkWriter w(buf);
  w.begin_message(family, NLM_F_REQUEST | NLM_F_DUMP, seq);
  w.genl_header(NL80211_CMD_GET_STATION, 0);
  w.put_u32(NL80211_ATTR_IFINDEX, ifindex);
  return finish(w);
}

std::size_t build_station_get(std::span<std::uint8_t> buf, std::uint16_t family,
                              std::uint32_t seq, std::uint32_t ifindex, const MacAddress& mac) {
  NetlinkWriter w(buf);
  w.begin_message(family, NLM_F_REQUEST, seq);
  w.genl_header(NL80211_CMD_GET_STATION, 0);
  w.put_u32(NL80211_ATTR_IFINDEX, ifindex);
  w.put_bytes(NL80211_ATTR_MAC, mac.data(), mac.size());
  return finish(w);
}

}  // namespace commap::hal::nl
