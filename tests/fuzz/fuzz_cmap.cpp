// libFuzzer target for the .cmap decoder. Half of the inputs get their header checksum fixed
// before decoding (chosen by the last byte), so the fuzzer also explores the structural checks
// behind the CRC. A map that decodes must predict without crashing and re-encode to a file that
// decodes to the same bytes.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "common/crc32.hpp"
#include "estimation/map_file.hpp"

using commap::estimation::CommMap;
using commap::estimation::MapFileCodec;
using commap::estimation::MapMeta;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static std::unique_ptr<CommMap> map = CommMap::create(commap::estimation::ModelConfig{});
  static std::unique_ptr<CommMap> again = CommMap::create(commap::estimation::ModelConfig{});
  std::vector<std::uint8_t> bytes(data, data + size);
  if (size > commap::estimation::kMapFileHeaderSize && (data[size - 1] & 1U) != 0) {
    const std::span<const std::uint8_t> body(bytes.data() + 32, bytes.size() - 32);
    const std::uint32_t crc = commap::crc32(body);
    const std::uint64_t payload = body.size();
    for (int i = 0; i < 8; ++i) bytes[16 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(payload >> (8 * i));
    for (int i = 0; i < 4; ++i) bytes[24 + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(crc >> (8 * i));
  }
  MapMeta meta;
  if (!MapFileCodec::decode(bytes, *map, meta)) return 0;
  if (map->ready()) {
    const commap::estimation::LocationPair q{{1.0, 2.0}, {10.0, 5.0}, 2};
    (void)map->predict(q);
    double u = 0.0;
    map->pm_utility({&q, 1}, {&u, 1});
  }
  const auto enc = MapFileCodec::encode(*map, meta, true);
  MapMeta meta2;
  if (!MapFileCodec::decode(enc, *again, meta2)) std::abort();
  if (MapFileCodec::encode(*again, meta2, true) != enc) std::abort();
  return 0;
}
