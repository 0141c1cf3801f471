#include "render/png_writer.hpp"

#include "io/atomic_file.hpp"

#include <zlib.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace slamlab::render {

namespace {

void put_u32(std::vector<unsigned char>* out, std::uint32_t v) {
  out->push_back(static_cast<unsigned char>(v >> 24));
  out->push_back(static_cast<unsigned char>(v >> 16));
  out->push_back(static_cast<unsigned char>(v >> 8));
  out->push_back(static_cast<unsigned char>(v));
}

void put_chunk(std::vector<unsigned char>* out, const char type[4], const unsigned char* data,
               std::size_t size) {
  put_u32(out, static_cast<std::uint32_t>(size));
  const std::size_t type_at = out->size();
  out->insert(out->end(), type, type + 4);
  if (size) out->insert(out->end(), data, data + size);
  const uLong crc = crc32(0L, out->data() + type_at, static_cast<uInt>(size + 4));
  put_u32(out, static_cast<std::uint32_t>(crc));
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
  unsigned char header[13];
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
  std::memcpy(header, ihdr, sizeof header);
  put_chunk(&out, "IHDR", header, sizeof header);

  z_stream stream{};
  deflateInit2(&stream, settings.zlib_level, Z_DEFLATED, 15, 8,
               settings.rle ? Z_RLE : Z_DEFAULT_STRATEGY);
  const std::size_t row_bytes = 1 + 3 * static_cast<std::size_t>(width);
  std::vector<unsigned char> row(row_bytes), previous(row_bytes, 0), filtered(row_bytes);
  std::vector<unsigned char> compressed(deflateBound(&stream, static_cast<uLong>(row_bytes * h)));
  stream.next_out = compressed.data();
  stream.avail_out = static_cast<uInt>(compressed.size());
  for (int y = 0; y < height; ++y) {
    // Cairo stores native-endian 32-bit xRGB: on little-endian the bytes are B, G, R, x.
    const std::uint32_t* src =
        reinterpret_cast<const std::uint32_t*>(pixels + static_cast<std::ptrdiff_t>(y) * stride);
    unsigned char* dst = row.data() + 1;
    for (int x = 0; x < width; ++x) {
      const std::uint32_t p = src[x];
      dst[3 * x] = static_cast<unsigned char>(p >> 16);
      dst[3 * x + 1] = static_cast<unsigned char>(p >> 8);
      dst[3 * x + 2] = static_cast<unsigned char>(p);
    }
    const unsigned char* input = row.data();
    if (settings.filter == 1) {
      filtered[0] = 1;
      for (std::size_t i = 1; i < row_bytes; ++i) {
        filtered[i] = static_cast<unsigned char>(row[i] - (i > 3 ? row[i - 3] : 0));
      }
      input = filtered.data();
    } else if (settings.filter == 2) {
      filtered[0] = 2;
      for (std::size_t i = 1; i < row_bytes; ++i)
        filtered[i] = static_cast<unsigned char>(row[i] - previous[i]);
      input = filtered.data();
      previous.swap(row);
    } else {
      row[0] = 0;
    }
    stream.next_in = const_cast<unsigned char*>(input);
    stream.avail_in = static_cast<uInt>(row_bytes);
    deflate(&stream, y + 1 == height ? Z_FINISH : Z_NO_FLUSH);
  }
  const std::size_t compressed_size = compressed.size() - stream.avail_out;
  deflateEnd(&stream);
  put_chunk(&out, "IDAT", compressed.data(), compressed_size);
  put_chunk(&out, "IEND", nullptr, 0);
  return out;
}

bool write_png(cairo_surface_t* image, const std::string& path, std::string* error,
               const PngSettings& settings) {
  const std::vector<unsigned char> png = encode_png(image, settings);
  return write_file_atomically(
      path, std::string_view(reinterpret_cast<const char*>(png.data()), png.size()), error);
}

}  // namespace slamlab::render
