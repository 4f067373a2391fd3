// HMAC-SHA256 through libsodium, the key file, and the replay window (see auth.hpp).
#include "firmware/wire/auth.hpp"

#include <sodium.h>

#include <cctype>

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
  if (hex.size() != 2 * kKeyBytes)
    return Error{"team key: " + std::to_string(hex.size()) + " hexadecimal digits, expected 64"};
  std::array<std::uint8_t, kKeyBytes> k{};
  auto digit = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < kKeyBytes; ++i) {
    const int hi = digit(hex[2 * i]), lo = digit(hex[2 * i + 1]);
    if (hi < 0 || lo < 0) return Error{"team key: character " + std::to_string(2 * i + (hi < 0 ? 0 : 1)) + " is not a hexadecimal digit"};
    k[i] = static_cast<std::uint8_t>(hi << 4 | lo);
  }
  return TeamKey(std::span<const std::uint8_t, kKeyBytes>(k));
}

Result<TeamKey> TeamKey::from_file(const std::string& path) {
  auto bytes = read_file(path, 4096);
  if (!bytes.ok()) return bytes.error();
  const auto& b = bytes.value();
  if (b.size() == kKeyBytes) return TeamKey(std::span<const std::uint8_t, kKeyBytes>(b.data(), kKeyBytes));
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
