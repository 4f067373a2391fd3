// The PNG decoder, through libpng from a byte buffer: gray, gray + alpha, RGB, RGBA and palette
// images at any bit depth come out as 8-bit (or, for 16-bit files, 16-bit) samples per channel.
// libpng reports errors by longjmp; the setjmp frame below creates no C++ objects, so nothing
// with a destructor is ever jumped over.
#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>

#include "planning/map_image.hpp"

namespace commap::planning {
namespace {

struct PngSource {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  std::size_t pos = 0;
  std::uint64_t max_pixels = 0;
  char message[200] = {};
};

void on_error(png_structp png, png_const_charp msg) {
  auto* src = static_cast<PngSource*>(png_get_error_ptr(png));
  std::snprintf(src->message, sizeof src->message, "%s", msg != nullptr ? msg : "unknown libpng error");
  png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}  // benign (e.g. unknown ancillary chunks)

void on_read(png_structp png, png_bytep out, png_size_t n) {
  auto* src = static_cast<PngSource*>(png_get_io_ptr(png));
  if (n > src->size - src->pos) png_error(png, "truncated: the file ends inside a chunk");
  std::memcpy(out, src->data + src->pos, n);
  src->pos += n;
}

// Reads the header and sets up the expansions; the caller sizes the buffers from the result.
struct PngShape {
  png_uint_32 width = 0, height = 0;
  int channels = 0, bit_depth = 0;
  std::size_t rowbytes = 0;
};
bool read_header(png_structp png, png_infop info, PngShape* shape) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info);
  const png_uint_32 h = png_get_image_height(png, info);
  auto* src = static_cast<PngSource*>(png_get_error_ptr(png));
  if (std::uint64_t{w} * h > src->max_pixels) png_error(png, "image has more pixels than the limit");
  const int color = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  (void)png_set_interlace_handling(png);
  png_read_update_info(png, info);
  shape->width = w;
  shape->height = h;
  shape->channels = png_get_channels(png, info);
  shape->bit_depth = png_get_bit_depth(png, info);
  shape->rowbytes = png_get_rowbytes(png, info);
  return true;
}

bool read_rows(png_structp png, png_infop info, png_bytepp rows) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_read_image(png, rows);
  png_read_end(png, info);
  return true;
}

}  // namespace

Result<RasterImage> decode_png(std::span<const std::uint8_t> bytes, std::string_view name, ImageLimits limits) {
  const std::string who = std::string(name) + ": PNG: ";
  if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0) return Error{who + "not a PNG file (bad signature)"};

  PngSource src;
  src.data = bytes.data();
  src.size = bytes.size();
  src.max_pixels = limits.max_pixels;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &src, on_error, on_warning);
  if (png == nullptr) return Error{who + "libpng could not start"};
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return Error{who + "libpng could not start"};
  }
  png_set_read_fn(png, &src, on_read);
  // Ancillary chunks (text, ICC profiles) are bounded so a small file cannot ask for much memory.
  png_set_chunk_malloc_max(png, 1u << 22);

  PngShape shape;
  std::vector<std::uint8_t> raw;
  std::vector<png_bytep> rows;
  bool ok = read_header(png, info, &shape);
  if (ok && (shape.channels < 1 || shape.channels > 4 || (shape.bit_depth != 8 && shape.bit_depth != 16))) {
    std::snprintf(src.message, sizeof src.message, "unexpected layout: %d channels of %d bits",
                  shape.channels, shape.bit_depth);
    ok = false;
  }
  if (ok) {
    raw.resize(shape.rowbytes * shape.height);
    rows.resize(shape.height);
    for (png_uint_32 y = 0; y < shape.height; ++y) rows[y] = raw.data() + y * shape.rowbytes;
    ok = read_rows(png, info, rows.data());
  }
  png_destroy_read_struct(&png, &info, nullptr);
  if (!ok) return Error{who + src.message + " (after " + std::to_string(src.pos) + " of " +
                        std::to_string(src.size) + " bytes)"};

  RasterImage img;
  img.width = static_cast<int>(shape.width);
  img.height = static_cast<int>(shape.height);
  img.channels = shape.channels;
  img.maxval = shape.bit_depth == 16 ? 65535 : 255;
  const std::size_t per_row = static_cast<std::size_t>(shape.width) * static_cast<std::size_t>(shape.channels);
  img.samples.resize(per_row * shape.height);
  for (png_uint_32 y = 0; y < shape.height; ++y) {
    const std::uint8_t* in = rows[y];
    std::uint16_t* out = img.samples.data() + y * per_row;
    if (shape.bit_depth == 8) {
      for (std::size_t i = 0; i < per_row; ++i) out[i] = in[i];
    } else {  // PNG stores 16-bit samples big-endian
      for (std::size_t i = 0; i < per_row; ++i) out[i] = static_cast<std::uint16_t>((in[2 * i] << 8) | in[2 * i + 1]);
    }
  }
  return img;
}

}  // namespace commap::planning
