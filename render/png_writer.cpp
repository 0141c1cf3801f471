#include "render/png_writer.hpp"

#include "io/atomic_file.hpp"

#include <libdeflate.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#if defined(__SSSE3__)
#include <tmmintrin.h>
#endif

namespace slamlab::render {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the RGB packing below stores 4-byte words in little-endian order");

namespace {

// Levels up to this one are zlib's; above, libdeflate's.
constexpr int kZlibLevels = 3;

void put_u32(std::vector<unsigned char>* out, std::uint32_t v) {
  out->push_back(static_cast<unsigned char>(v >> 24));
  out->push_back(static_cast<unsigned char>(v >> 16));
  out->push_back(static_cast<unsigned char>(v >> 8));
  out->push_back(static_cast<unsigned char>(v));
}

// Appends a chunk whose data is already at the end of *out (after its length and type).
void close_chunk(std::vector<unsigned char>* out, std::size_t type_at) {
  const std::uint32_t crc = libdeflate_crc32(0, out->data() + type_at, out->size() - type_at);
  put_u32(out, crc);
}

void put_chunk(std::vector<unsigned char>* out, const char type[4], const unsigned char* data,
               std::size_t size) {
  put_u32(out, static_cast<std::uint32_t>(size));
  const std::size_t type_at = out->size();
  out->insert(out->end(), type, type + 4);
  if (size) out->insert(out->end(), data, data + size);
  close_chunk(out, type_at);
}

// One compressor per level and thread, kept: allocating one costs about as much as a
// small frame's compression.
libdeflate_compressor* compressor_for(int level) {
  struct Cache {
    std::array<libdeflate_compressor*, 13> by_level{};
    ~Cache() {
      for (libdeflate_compressor* c : by_level)
        if (c) libdeflate_free_compressor(c);
    }
  };
  thread_local Cache cache;
  const int l = std::clamp(level, 1, 12);
  libdeflate_compressor*& c = cache.by_level[static_cast<std::size_t>(l)];
  if (!c) c = libdeflate_alloc_compressor(l);
  if (!c) throw std::bad_alloc();
  return c;
}

// Bytes filter_row may write past a row's end (overwritten by the next row).
constexpr std::size_t kRowSlack = 16;

// Byte-wise a - b (mod 256 in each byte) of two packed pixels: PNG's filters subtract per
// byte, and the byte order of the channels does not matter to it.
inline std::uint32_t subtract_bytes(std::uint32_t a, std::uint32_t b) {
  constexpr std::uint32_t kHigh = 0x80808080u;
  return ((a | kHigh) - (b & ~kHigh)) ^ ((a ^ ~b) & kHigh);
}

// One row of xRGB pixels, filtered (0 none, 1 sub, 2 up; above null on the first row) as
// R, G, B bytes into out; writes up to kRowSlack bytes past the row's 3 * width. The
// filter works on the 4-byte pixels before they are packed to 3 bytes, the same bytes as
// packing first.
void filter_row(const std::uint32_t* row, const std::uint32_t* above, int width, int filter,
                unsigned char* out) {
  int x = 0;
#if defined(__SSSE3__)
  // Four pixels at a time: subtract, then one shuffle picks R, G, B of each.
  const __m128i to_rgb = _mm_setr_epi8(2, 1, 0, 6, 5, 4, 10, 9, 8, 14, 13, 12, -1, -1, -1, -1);
  __m128i previous = _mm_setzero_si128();  // the last four pixels, for the sub filter
  for (; x + 4 <= width; x += 4) {
    const __m128i pixels = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + x));
    __m128i d = pixels;
    if (filter == 2 && above != nullptr) {
      d = _mm_sub_epi8(pixels, _mm_loadu_si128(reinterpret_cast<const __m128i*>(above + x)));
    } else if (filter == 1) {
      d = _mm_sub_epi8(pixels, _mm_alignr_epi8(pixels, previous, 12));
      previous = pixels;
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 3 * x), _mm_shuffle_epi8(d, to_rgb));
  }
#endif
  for (; x < width; ++x) {
    std::uint32_t d = row[x];
    if (filter == 2 && above != nullptr) d = subtract_bytes(d, above[x]);
    if (filter == 1 && x > 0) d = subtract_bytes(d, row[x - 1]);
    out[3 * x] = static_cast<unsigned char>(d >> 16);
    out[3 * x + 1] = static_cast<unsigned char>(d >> 8);
    out[3 * x + 2] = static_cast<unsigned char>(d);
  }
}

}  // namespace

std::vector<unsigned char> encode_png(cairo_surface_t* image, const PngSettings& settings) {
  cairo_surface_flush(image);
  const int width = cairo_image_surface_get_width(image);
  const int height = cairo_image_surface_get_height(image);
  const int stride = cairo_image_surface_get_stride(image);
  const unsigned char* pixels = cairo_image_surface_get_data(image);
  std::vector<unsigned char> out;
  if (!pixels || width <= 0 || height <= 0) return out;

  static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  out.insert(out.end(), signature, signature + 8);
  const std::uint32_t w = static_cast<std::uint32_t>(width), h = static_cast<std::uint32_t>(height);
  const unsigned char ihdr[13] = {static_cast<unsigned char>(w >> 24),
                                  static_cast<unsigned char>(w >> 16),
                                  static_cast<unsigned char>(w >> 8),
                                  static_cast<unsigned char>(w),
                                  static_cast<unsigned char>(h >> 24),
                                  static_cast<unsigned char>(h >> 16),
                                  static_cast<unsigned char>(h >> 8),
                                  static_cast<unsigned char>(h),
                                  8,
                                  2,
                                  0,
                                  0,
                                  0};  // 8 bit, RGB, deflate, adaptive filters, no interlace
  put_chunk(&out, "IHDR", ihdr, sizeof ihdr);

  // The filtered scanlines of the whole image, compressed in one call.
  const std::size_t row_bytes = 1 + 3 * static_cast<std::size_t>(width);
  // Kept per thread: zeroing 2.7 MB anew for each frame showed in the profile. The slack
  // takes the last row's 16-byte stores (filter_row).
  thread_local std::vector<unsigned char> filtered;
  filtered.resize(row_bytes * h + kRowSlack);
  const int filter = settings.filter == 1 || settings.filter == 2 ? settings.filter : 0;
  for (int y = 0; y < height; ++y) {
    // Cairo stores native-endian 32-bit xRGB: 0x00RRGGBB as a number.
    const auto* row =
        reinterpret_cast<const std::uint32_t*>(pixels + static_cast<std::ptrdiff_t>(y) * stride);
    const auto* above = y > 0 ? reinterpret_cast<const std::uint32_t*>(
                                    pixels + static_cast<std::ptrdiff_t>(y - 1) * stride)
                              : nullptr;
    unsigned char* dst = filtered.data() + static_cast<std::size_t>(y) * row_bytes;
    dst[0] = static_cast<unsigned char>(filter);
    filter_row(row, above, width, filter, dst + 1);
  }
  const std::size_t filtered_size = row_bytes * h;

  const std::size_t length_at = out.size();
  put_u32(&out, 0);  // the IDAT length, known after compressing
  const std::size_t type_at = out.size();
  out.insert(out.end(), {'I', 'D', 'A', 'T'});
  const std::size_t data_at = out.size();
  std::size_t compressed_size = 0;
  if (settings.level <= kZlibLevels) {
    // zlib's fast levels skip the hashing inside long matches, which the flat colour of a
    // frame is full of; libdeflate's hash every byte and are slower there (bench_render).
    // zlib makes the raw deflate stream; the zlib wrapper and its checksum (libdeflate's is
    // vectorized, zlib's is not) are ours.
    z_stream stream{};
    if (deflateInit2(&stream, std::max(1, settings.level), Z_DEFLATED, -15, 8,
                     Z_DEFAULT_STRATEGY) != Z_OK)
      return {};
    // Into a buffer kept per thread (the bound is the image's size; zeroing it each time
    // showed in the profile), then the few compressed bytes into out.
    thread_local std::vector<unsigned char> raw;
    raw.resize(deflateBound(&stream, static_cast<uLong>(filtered_size)));
    stream.next_in = filtered.data();
    stream.avail_in = static_cast<uInt>(filtered_size);
    stream.next_out = raw.data();
    stream.avail_out = static_cast<uInt>(raw.size());
    const int status = deflate(&stream, Z_FINISH);
    const std::size_t raw_size = raw.size() - stream.avail_out;
    deflateEnd(&stream);
    if (status != Z_STREAM_END) return {};
    out.push_back(0x78);  // deflate, 32 KiB window
    out.push_back(0x01);  // fastest compression; (0x78 * 256 + 0x01) % 31 == 0
    out.insert(out.end(), raw.begin(), raw.begin() + static_cast<std::ptrdiff_t>(raw_size));
    put_u32(&out, libdeflate_adler32(1, filtered.data(), filtered_size));
    compressed_size = 2 + raw_size + 4;
  } else {
    libdeflate_compressor* compressor = compressor_for(settings.level);
    const std::size_t bound = libdeflate_zlib_compress_bound(compressor, filtered_size);
    out.resize(data_at + bound);
    compressed_size = libdeflate_zlib_compress(compressor, filtered.data(), filtered_size,
                                               out.data() + data_at, bound);
    if (compressed_size == 0) return {};  // cannot happen with the bound's room
  }
  out.resize(data_at + compressed_size);
  const auto n = static_cast<std::uint32_t>(compressed_size);
  out[length_at] = static_cast<unsigned char>(n >> 24);
  out[length_at + 1] = static_cast<unsigned char>(n >> 16);
  out[length_at + 2] = static_cast<unsigned char>(n >> 8);
  out[length_at + 3] = static_cast<unsigned char>(n);
  close_chunk(&out, type_at);
  put_chunk(&out, "IEND", nullptr, 0);
  return out;
}

bool pack_rgb(cairo_surface_t* image, std::vector<unsigned char>* rgb) {
  cairo_surface_flush(image);
  const int width = cairo_image_surface_get_width(image);
  const int height = cairo_image_surface_get_height(image);
  const int stride = cairo_image_surface_get_stride(image);
  const unsigned char* pixels = cairo_image_surface_get_data(image);
  if (!pixels || width <= 0 || height <= 0) return false;
  const std::size_t row_bytes = 3 * static_cast<std::size_t>(width);
  rgb->resize(row_bytes * static_cast<std::size_t>(height) + kRowSlack);
  for (int y = 0; y < height; ++y) {
    filter_row(
        reinterpret_cast<const std::uint32_t*>(pixels + static_cast<std::ptrdiff_t>(y) * stride),
        nullptr, width, 0, rgb->data() + static_cast<std::size_t>(y) * row_bytes);
  }
  rgb->resize(row_bytes * static_cast<std::size_t>(height));
  return true;
}

bool write_png(cairo_surface_t* image, const std::string& path, std::string* error,
               const PngSettings& settings) {
  const std::vector<unsigned char> png = encode_png(image, settings);
  if (png.empty()) {
    if (error) *error = path + ": cannot encode the image as PNG";
    return false;
  }
  return write_file_atomically(
      path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()), error);
}

}  // namespace slamlab::render
