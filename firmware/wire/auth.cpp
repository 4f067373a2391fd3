// HMAC-SHA256 through libsodium, the key file, and the replay window (see auth.hpp).
#include "firmware/wire/auth.hpp"
#include "common/hex_digit.hpp"

#include <sodium.h>

#include <algorithm>
#include <cctype>
#include <cstdio>

#include "common/file_io.hpp"

namespace commap::firmware::wire {

TeamKey::TeamKey(std::span<const std::uint8_t, kKeyBytes> key) {
  // sodium_init() returns 1 when already initialised; -1 only when it cannot run at all, and
  // HMAC-SHA256 needs none of what it sets up (it picks implementations and the RNG).
  const int rc = sodium_init();
  (void)rc;
  for (std::size_t i = 0; i < kKeyBytes; ++i) key_[i] = key[i];
}

Result<TeamKey> TeamKey::from_hex(std::string_view hex) {
  while (!hex.empty() && std::isspace(static_cast<unsigned char>(hex.front()))) hex.remove_prefix(1);
  while (!hex.empty() && std::isspace(static_cast<unsigned char>(hex.back()))) hex.remove_suffix(1);
  // A character that is no digit is named before the count: a key saved with a byte order mark
  // or in quotes was refused as "67 hexadecimal digits", which it does not have.
  for (std::size_t i = 0; i < hex.size(); ++i)
    if (hex_digit(hex[i]) < 0) {
      char byte[16];
      std::snprintf(byte, sizeof byte, " (byte 0x%02x)", static_cast<unsigned char>(hex[i]));
      return Error{"team key: character " + std::to_string(i) + " is not a hexadecimal digit" +
                   (std::isprint(static_cast<unsigned char>(hex[i])) ? std::string() : std::string(byte))};
    }
  if (hex.size() != 2 * kKeyBytes)
    return Error{"team key: " + std::to_string(hex.size()) + " hexadecimal digits, expected 64"};
  std::array<std::uint8_t, kKeyBytes> k{};
  for (std::size_t i = 0; i < kKeyBytes; ++i)
    k[i] = static_cast<std::uint8_t>(hex_digit(hex[2 * i]) << 4 | hex_digit(hex[2 * i + 1]));
  return TeamKey(std::span<const std::uint8_t, kKeyBytes>(k));
}

Result<TeamKey> TeamKey::from_file(const std::string& path) {
  auto bytes = read_file(path, 4096);
  if (!bytes.ok()) return bytes.error();
  const auto& b = bytes.value();
  // 32 bytes are a raw key unless they are all hexadecimal digits and blanks: a hex key cut short
  // (31 digits and a newline, a 16-byte key's 32 digits) was taken as a raw key, silently
  // another key than the team's. A random raw key is all such bytes with odds of (28/256)^32.
  const bool text = std::all_of(b.begin(), b.end(), [](std::uint8_t c) {
    return hex_digit(static_cast<char>(c)) >= 0 || std::isspace(c);
  });
  if (b.size() == kKeyBytes && !text) return TeamKey(std::span<const std::uint8_t, kKeyBytes>(b.data(), kKeyBytes));
  auto key = from_hex(std::string_view(reinterpret_cast<const char*>(b.data()), b.size()));
  if (!key.ok()) return Error{path + ": " + key.error().message + " (a key file holds 64 hexadecimal digits or 32 raw bytes)"};
  return key;
}

Tag TeamKey::sign(std::span<const std::uint8_t> message) const {
  Tag t{};
  crypto_auth_hmacsha256(t.data(), message.data(), message.size(), key_.data());
  return t;
}

bool TeamKey::verify(std::span<const std::uint8_t> message, std::span<const std::uint8_t, kTagBytes> tag) const {
  return crypto_auth_hmacsha256_verify(tag.data(), message.data(), message.size(), key_.data()) == 0;
}

ReplayWindow::Verdict ReplayWindow::check(int sender, std::uint64_t seq) const {
  if (sender < 0 || sender >= kMaxSenders) return Verdict::kBadSender;
  const Sender& s = senders_[static_cast<std::size_t>(sender)];
  if (!s.seen || seq > s.newest) return Verdict::kFresh;
  const std::uint64_t back = s.newest - seq;
  if (back >= kWindow) return Verdict::kTooOld;
  return (s.bits >> back) & 1u ? Verdict::kReplayed : Verdict::kFresh;
}

void ReplayWindow::accept(int sender, std::uint64_t seq) {
  if (sender < 0 || sender >= kMaxSenders) return;
  Sender& s = senders_[static_cast<std::size_t>(sender)];
  if (!s.seen) {
    s = {true, seq, 1};
    return;
  }
  if (seq > s.newest) {
    const std::uint64_t shift = seq - s.newest;
    s.bits = shift >= 64 ? 0 : s.bits << shift;
    s.bits |= 1;
    s.newest = seq;
  } else {
    const std::uint64_t back = s.newest - seq;
    if (back < kWindow) s.bits |= std::uint64_t{1} << back;
  }
}

}  // namespace commap::firmware::wire
