// The incremental frame finder: arbitrary chunking, false headers, checksum and length errors,
// its counters, no allocation, and a stream with 1 % of its bytes corrupted.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <vector>

#include "hal/kobuki/feedback.hpp"
#include "hal/kobuki/frame_finder.hpp"
#include "tests/support/heap_tripwire.hpp"

namespace commap::hal::kobuki {
namespace {

using Bytes = std::vector<std::uint8_t>;

// A feedback frame with random field values (random bytes make false headers more likely than
// the real stream does), sometimes with 3 gyro samples and requested extras.
Bytes random_frame(std::mt19937_64& rng) {
  Feedback fb;
  auto* raw = reinterpret_cast<std::uint8_t*>(&fb.basic);
  for (std::size_t i = 0; i < sizeof fb.basic; ++i) raw[i] = static_cast<std::uint8_t>(rng());
  fb.inertial.heading = static_cast<std::int16_t>(rng());
  fb.inertial.heading_rate = static_cast<std::int16_t>(rng());
  fb.cliff = {static_cast<std::uint16_t>(rng() & 0xFFF), static_cast<std::uint16_t>(rng() & 0xFFF),
              static_cast<std::uint16_t>(rng() & 0xFFF)};
  fb.gyro.frame_id = static_cast<std::uint8_t>(rng());
  fb.gyro.samples = static_cast<std::uint8_t>(2 + rng() % 2);
  for (auto& s : fb.gyro.sample) s = {static_cast<std::int16_t>(rng()), static_cast<std::int16_t>(rng()), static_cast<std::int16_t>(rng())};
  fb.firmware.raw = static_cast<std::uint32_t>(rng());
  PayloadBuilder b;
  for (std::uint8_t id : {1, 3, 4, 5, 6, 13, 16}) EXPECT_TRUE(b.append(id, fb));
  if (rng() % 10 == 0) {
    EXPECT_TRUE(b.append(kFbFirmwareVersion, fb));
  }
  const FrameBuffer f = b.frame();
  return Bytes(f.bytes.begin(), f.bytes.begin() + f.size);
}

struct Found {
  std::uint64_t offset;  // of the frame's first byte in the stream
  Bytes frame;
};

// Feeds `stream` in chunks of random size 1..max_chunk and returns the frames found, each with
// its position in the stream.
std::vector<Found> find_all(const Bytes& stream, std::size_t max_chunk, std::uint64_t seed, FrameFinder& f) {
  std::vector<Found> out;
  std::mt19937_64 rng(seed);
  auto take = [&](std::span<const std::uint8_t> p) {
    const std::uint64_t frame_end = f.counters().bytes_in - f.buffered() + p.size() + 4;
    const std::uint64_t offset = frame_end - p.size() - 4;
    Found x{offset, Bytes(stream.begin() + static_cast<std::ptrdiff_t>(offset),
                          stream.begin() + static_cast<std::ptrdiff_t>(frame_end))};
    EXPECT_TRUE(std::equal(p.begin(), p.end(), x.frame.begin() + 3));
    out.push_back(std::move(x));
  };
  std::size_t pos = 0;
  while (pos < stream.size()) {
    const std::size_t n = std::min(stream.size() - pos, 1 + static_cast<std::size_t>(rng() % max_chunk));
    f.push(std::span<const std::uint8_t>(stream.data() + pos, n), take);
    pos += n;
  }
  f.finish(take);
  return out;
}

Bytes concat(const std::vector<Bytes>& frames, std::vector<std::uint64_t>* offsets = nullptr) {
  Bytes s;
  for (const Bytes& fr : frames) {
    if (offsets) offsets->push_back(s.size());
    s.insert(s.end(), fr.begin(), fr.end());
  }
  return s;
}

TEST(KobukiFinder, AnyChunkingFindsEveryFrame) {
  std::mt19937_64 rng(7);
  std::vector<Bytes> frames;
  for (int i = 0; i < 200; ++i) frames.push_back(random_frame(rng));
  const Bytes stream = concat(frames);
  for (std::size_t chunk : {1u, 2u, 3u, 7u, 80u, 81u, 300u, 5000u}) {
    FrameFinder f;
    const auto found = find_all(stream, chunk, chunk, f);
    ASSERT_EQ(found.size(), frames.size()) << "chunk " << chunk;
    for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(found[i].frame, frames[i]);
    EXPECT_EQ(f.counters().frames_ok, frames.size());
    EXPECT_EQ(f.counters().checksum_errors, 0u);
    EXPECT_EQ(f.counters().skipped_bytes, 0u);
    EXPECT_EQ(f.counters().bytes_in, stream.size());
  }
}

TEST(KobukiFinder, GarbageIsSkippedAndCounted) {
  std::mt19937_64 rng(1);
  const Bytes a = random_frame(rng), b = random_frame(rng);
  Bytes s = {0x00, 0x13, 0x55, 0xAA, 0x00};  // a lone 0xAA that is not followed by 0x55
  s.insert(s.end(), a.begin(), a.end());
  s.insert(s.end(), {0x01, 0x02, 0x03});
  s.insert(s.end(), b.begin(), b.end());
  FrameFinder f;
  const auto found = find_all(s, 1000, 1, f);
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].frame, a);
  EXPECT_EQ(found[1].frame, b);
  EXPECT_EQ(f.counters().skipped_bytes, 8u);
}

TEST(KobukiFinder, FalseHeaderWithHugeLengthCostsOnlyItself) {
  std::mt19937_64 rng(2);
  std::vector<Bytes> frames;
  for (int i = 0; i < 6; ++i) frames.push_back(random_frame(rng));
  Bytes s = {0xAA, 0x55, 0xFF, 0x01};  // claims 255 payload bytes, which swallow 3 real frames
  const Bytes rest = concat(frames);
  s.insert(s.end(), rest.begin(), rest.end());
  FrameFinder f;
  const auto found = find_all(s, 50, 3, f);
  ASSERT_EQ(found.size(), frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) EXPECT_EQ(found[i].frame, frames[i]);
  EXPECT_EQ(f.counters().checksum_errors, 1u);
  EXPECT_EQ(f.counters().skipped_bytes, 4u);
}

TEST(KobukiFinder, FalseHeaderAtTheEndIsResolvedByFinish) {
  std::mt19937_64 rng(3);
  const Bytes a = random_frame(rng);
  Bytes s = {0xAA, 0x55, 0xC8};  // LEN 200: only one 81-byte frame follows before the end
  s.insert(s.end(), a.begin(), a.end());
  FrameFinder f;
  std::span<const std::uint8_t> p;
  EXPECT_EQ(f.feed(s), s.size());
  EXPECT_FALSE(f.next(p));  // still waiting for the 200 bytes the false header promised
  ASSERT_TRUE(f.next(p, true));
  EXPECT_TRUE(std::equal(p.begin(), p.end(), a.begin() + 3, a.end() - 1));
  EXPECT_EQ(f.counters().truncated_frames, 1u);
}

TEST(KobukiFinder, CorruptedFramesCostOnlyThemselves) {
  std::mt19937_64 rng(4);
  std::vector<Bytes> frames;
  for (int i = 0; i < 5; ++i) frames.push_back(random_frame(rng));
  std::vector<std::uint64_t> offsets;
  Bytes s = concat(frames, &offsets);
  s[offsets[1] + 2] = 0xF0;  // frame 1: LEN made larger, so its candidate spans frames 2 and 3
  s[offsets[3] + 20] ^= 0x10;  // frame 3: a payload bit flipped
  FrameFinder f;
  const auto found = find_all(s, 64, 4, f);
  ASSERT_EQ(found.size(), 3u);
  EXPECT_EQ(found[0].frame, frames[0]);
  EXPECT_EQ(found[1].frame, frames[2]);
  EXPECT_EQ(found[2].frame, frames[4]);
  EXPECT_EQ(f.counters().checksum_errors, 2u);
  EXPECT_EQ(f.counters().skipped_bytes, frames[1].size() + frames[3].size());
}

TEST(KobukiFinder, TooShortLengthAndUntiledPayloadAreMalformed) {
  std::mt19937_64 rng(5);
  const Bytes a = random_frame(rng);
  // LEN 1 and LEN 0 cannot hold a sub-payload header.
  Bytes s = {0xAA, 0x55, 0x01, 0x07, 0x06, 0xAA, 0x55, 0x00, 0x00};
  // Good checksum, but the sub-payload claims 5 bytes where 2 are left.
  const Bytes bad = {0xAA, 0x55, 0x04, 0x03, 0x05, 0x01, 0x02, static_cast<std::uint8_t>(0x04 ^ 0x03 ^ 0x05 ^ 0x01 ^ 0x02)};
  s.insert(s.end(), bad.begin(), bad.end());
  s.insert(s.end(), a.begin(), a.end());
  FrameFinder f;
  const auto found = find_all(s, 1000, 5, f);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].frame, a);
  EXPECT_EQ(f.counters().malformed_frames, 3u);
  EXPECT_EQ(f.counters().checksum_errors, 0u);
}

TEST(KobukiFinder, BytesAreAccountedFor) {
  std::mt19937_64 rng(6);
  Bytes s;
  for (int i = 0; i < 300; ++i) {
    const Bytes fr = random_frame(rng);
    s.insert(s.end(), fr.begin(), fr.end());
    for (int g = static_cast<int>(rng() % 5); g > 0; --g) s.push_back(static_cast<std::uint8_t>(rng()));
  }
  FrameFinder f;
  std::uint64_t frame_bytes = 0;
  for (const auto& x : find_all(s, 200, 6, f)) frame_bytes += x.frame.size();
  EXPECT_EQ(f.counters().bytes_in, s.size());
  EXPECT_EQ(frame_bytes + f.counters().skipped_bytes + f.buffered(), s.size());
  EXPECT_EQ(f.buffered(), 0u);
}

TEST(KobukiFinder, PushAndDecodeDoNotAllocate) {
  std::mt19937_64 rng(8);
  std::vector<Bytes> frames;
  for (int i = 0; i < 50; ++i) frames.push_back(random_frame(rng));
  Bytes s = concat(frames);
  s[100] ^= 0x04;
  FrameFinder f;
  Feedback fb;
  std::uint64_t n = 0;
  {
    test::HeapTripwire wire(test::HeapTripwire::Mode::kFail);
    for (std::size_t pos = 0; pos < s.size(); pos += 37) {
      const std::size_t len = std::min<std::size_t>(37, s.size() - pos);
      f.push(std::span<const std::uint8_t>(s.data() + pos, len),
             [&](std::span<const std::uint8_t> p) { n += decode_payload(p, fb).ok >= 7 ? 1 : 0; });
    }
    EXPECT_EQ(wire.violations(), 0u);
  }
  EXPECT_EQ(n, 49u);  // every frame but the one with the flipped bit, fully decoded
}

// 1 % of the bytes get one random bit flipped. An 8-bit XOR checksum catches every odd number
// of flips in one bit position, but two flips in the same bit position of one frame cancel, so
// some corrupted frames pass: they are counted and allowed here, because their content is
// checked downstream (the odometry rejects implausible steps, and the encoders, timestamp and
// gyro heading are absolute values, so a bad reading is undone by the next good one). What must
// hold without exception: every frame none of whose bytes was touched is found, and every frame
// found whose bytes are all untouched is exactly a frame that was sent, at its place.
TEST(KobukiFinder, OnePercentCorruptionLosesNoIntactFrameAndInventsNone) {
  for (std::uint64_t seed : {11u, 12u, 13u}) {
    std::mt19937_64 rng(seed);
    std::vector<Bytes> frames;
    for (int i = 0; i < 6000; ++i) frames.push_back(random_frame(rng));
    std::vector<std::uint64_t> offsets;
    Bytes s = concat(frames, &offsets);
    std::vector<bool> touched(s.size(), false);
    std::vector<std::size_t> positions(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) positions[i] = i;
    std::shuffle(positions.begin(), positions.end(), rng);
    const std::size_t flips = s.size() / 100;
    for (std::size_t k = 0; k < flips; ++k) {
      s[positions[k]] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
      touched[positions[k]] = true;
    }
    auto intact = [&](std::uint64_t off, std::size_t len) {
      return std::none_of(touched.begin() + static_cast<std::ptrdiff_t>(off),
                          touched.begin() + static_cast<std::ptrdiff_t>(off + len), [](bool t) { return t; });
    };
    std::map<std::uint64_t, std::size_t> sent_at;
    for (std::size_t i = 0; i < frames.size(); ++i) sent_at[offsets[i]] = i;

    FrameFinder f;
    const auto found = find_all(s, 256, seed, f);
    std::size_t passed_corrupted = 0, invented = 0;
    std::map<std::uint64_t, bool> found_at;
    for (const Found& x : found) {
      found_at[x.offset] = true;
      if (!intact(x.offset, x.frame.size())) { ++passed_corrupted; continue; }
      const auto it = sent_at.find(x.offset);
      if (it == sent_at.end() || frames[it->second] != x.frame) ++invented;
    }
    std::size_t intact_frames = 0, lost = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      if (!intact(offsets[i], frames[i].size())) continue;
      ++intact_frames;
      if (!found_at.count(offsets[i])) ++lost;
    }
    EXPECT_EQ(lost, 0u) << "seed " << seed;
    EXPECT_EQ(invented, 0u) << "seed " << seed;
    EXPECT_GT(intact_frames, frames.size() / 3);  // the test must exercise both kinds
    EXPECT_GT(f.counters().checksum_errors, frames.size() / 3);
    std::printf("seed %llu: %zu frames, %zu bit flips, %zu intact (all found), %zu corrupted frames passed the "
                "checksum, %llu checksum errors, %llu malformed\n",
                static_cast<unsigned long long>(seed), frames.size(), flips, intact_frames, passed_corrupted,
                static_cast<unsigned long long>(f.counters().checksum_errors),
                static_cast<unsigned long long>(f.counters().malformed_frames));
  }
}

}  // namespace
}  // namespace commap::hal::kobuki
