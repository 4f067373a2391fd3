// The PGM decoder (Netpbm P5 binary and P2 plain gray maps, maxval 1..65535), written by hand so
// that every length is checked against the bytes present and every error names its offset.
#include <algorithm>
#include <string>

#include "planning/map_image.hpp"

namespace commap::planning {
namespace {

class PgmReader {
 public:
  PgmReader(std::span<const std::uint8_t> bytes, std::string_view name) : b_(bytes), name_(name) {}

  Error error(const std::string& what) const {
    return Error{std::string(name_) + ": PGM: " + what + " (at byte offset " + std::to_string(pos_) + ")"};
  }
  std::size_t pos() const { return pos_; }
  std::size_t left() const { return b_.size() - pos_; }
  const std::uint8_t* here() const { return b_.data() + pos_; }
  void advance(std::size_t n) { pos_ += n; }

  static bool is_space(std::uint8_t c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

  // Whitespace and '#' comments (to the end of the line), as the header allows between tokens.
  void skip_space_and_comments() {
    while (pos_ < b_.size()) {
      if (is_space(b_[pos_])) {
        ++pos_;
      } else if (b_[pos_] == '#') {
        while (pos_ < b_.size() && b_[pos_] != '\n' && b_[pos_] != '\r') ++pos_;
      } else {
        return;
      }
    }
  }

  // A decimal number of at most `max` after optional whitespace; `what` names it in errors.
  Result<std::uint32_t> number(const char* what, std::uint32_t max) {
    skip_space_and_comments();
    if (pos_ >= b_.size()) return error(std::string("file ends before the ") + what);
    if (b_[pos_] < '0' || b_[pos_] > '9') {
      return error(std::string("expected the ") + what + " (a decimal number), found byte " +
                   std::to_string(b_[pos_]));
    }
    std::uint64_t v = 0;
    while (pos_ < b_.size() && b_[pos_] >= '0' && b_[pos_] <= '9') {
      v = v * 10 + static_cast<std::uint64_t>(b_[pos_] - '0');
      if (v > max) return error(std::string("the ") + what + " is larger than " + std::to_string(max));
      ++pos_;
    }
    // A number must end at whitespace, a comment or the end of the file ("12x" is malformed).
    if (pos_ < b_.size() && !is_space(b_[pos_]) && b_[pos_] != '#') {
      return error(std::string("the ") + what + " is followed by byte " + std::to_string(b_[pos_]) +
                   " instead of whitespace");
    }
    return static_cast<std::uint32_t>(v);
  }

 private:
  std::span<const std::uint8_t> b_;
  std::string_view name_;
  std::size_t pos_ = 0;
};

}  // namespace

Result<RasterImage> decode_pgm(std::span<const std::uint8_t> bytes, std::string_view name, ImageLimits limits) {
  PgmReader r(bytes, name);
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '2')) {
    return r.error("not a gray map: the file must start with \"P5\" (binary) or \"P2\" (plain)");
  }
  const bool binary = bytes[1] == '5';
  r.advance(2);
  if (r.left() > 0 && !PgmReader::is_space(*r.here()) && *r.here() != '#') {
    return r.error("the magic number must be followed by whitespace");
  }
  constexpr std::uint32_t kMaxSide = 1u << 20;
  auto width = r.number("width", kMaxSide);
  if (!width) return width.error();
  auto height = r.number("height", kMaxSide);
  if (!height) return height.error();
  auto maxval = r.number("maxval", 65535);
  if (!maxval) return maxval.error();
  if (width.value() == 0 || height.value() == 0) return r.error("width and height must be at least 1");
  if (maxval.value() == 0) return r.error("maxval must be between 1 and 65535, got 0");

  const std::uint64_t pixels = std::uint64_t{width.value()} * height.value();
  if (pixels > limits.max_pixels) {
    return r.error("image of " + std::to_string(width.value()) + " x " + std::to_string(height.value()) +
                   " pixels is larger than the limit of " + std::to_string(limits.max_pixels) + " pixels");
  }

  RasterImage img;
  img.width = static_cast<int>(width.value());
  img.height = static_cast<int>(height.value());
  img.channels = 1;
  img.maxval = static_cast<int>(maxval.value());
  const std::uint32_t mv = maxval.value();

  if (binary) {
    // Exactly one whitespace byte separates the header from the raster.
    if (r.left() == 0) return r.error("file ends before the raster (truncated)");
    r.advance(1);
    const std::uint64_t bps = mv < 256 ? 1 : 2;  // 16-bit samples are big-endian
    const std::uint64_t need = pixels * bps;
    if (r.left() < need) {
      return r.error("truncated: the raster of " + std::to_string(img.width) + " x " + std::to_string(img.height) +
                     " pixels needs " + std::to_string(need) + " bytes, the file has " + std::to_string(r.left()));
    }
    img.samples.resize(pixels);
    const std::uint8_t* p = r.here();
    for (std::uint64_t i = 0; i < pixels; ++i) {
      const std::uint32_t v = bps == 1 ? p[i] : (std::uint32_t{p[2 * i]} << 8) | p[2 * i + 1];
      if (v > mv) {
        r.advance(static_cast<std::size_t>(i * bps));
        return r.error("sample " + std::to_string(v) + " of pixel " + std::to_string(i) + " exceeds maxval " +
                       std::to_string(mv));
      }
      img.samples[i] = static_cast<std::uint16_t>(v);
    }
    return img;
  }

  // Plain PGM: every sample takes at least one digit plus a separator, so a file too short to
  // hold them is refused before the raster is allocated.
  if (r.left() + 1 < 2 * pixels) {
    return r.error("truncated: " + std::to_string(pixels) + " plain samples cannot fit in the remaining " +
                   std::to_string(r.left()) + " bytes");
  }
  img.samples.resize(pixels);
  for (std::uint64_t i = 0; i < pixels; ++i) {
    auto v = r.number("sample", 65535);
    if (!v) return Error{v.error().message + " [pixel " + std::to_string(i) + "]"};
    if (v.value() > mv) {
      return r.error("sample " + std::to_string(v.value()) + " of pixel " + std::to_string(i) +
                     " exceeds maxval " + std::to_string(mv));
    }
    img.samples[i] = static_cast<std::uint16_t>(v.value());
  }
  return img;
}

Result<RasterImage> decode_image(std::span<const std::uint8_t> bytes, std::string_view name, ImageLimits limits) {
  if (bytes.size() >= 2 && bytes[0] == 'P' && (bytes[1] == '5' || bytes[1] == '2')) {
    return decode_pgm(bytes, name, limits);
  }
  static constexpr std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() >= 8 && std::equal(kPngSignature, kPngSignature + 8, bytes.begin())) {
    return decode_png(bytes, name, limits);
  }
  return Error{std::string(name) + ": unsupported image format: neither a PGM (P5/P2) nor a PNG file"};
}

}  // namespace commap::planning
