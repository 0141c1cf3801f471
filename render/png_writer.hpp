#pragma once

// PNG encoding of opaque Cairo image surfaces. Cairo's own writer uses libpng's default
// zlib level and adaptive filtering (25 to 45 ms a 1280x720 frame here); frames are mostly
// flat colour, which a fast deflate level with the "up" filter packs nearly as small at a
// fraction of the time (measured in bench/bench_render.cpp).

#include <cairo.h>

#include <string>
#include <vector>

namespace slamlab::render {

struct PngSettings {
  int zlib_level = 2;  // 1..9
  bool rle = false;    // zlib's Z_RLE strategy instead of the default
  int filter = 2;      // PNG filter for every row: 0 none, 1 sub, 2 up
};

// Encodes an RGB24 or ARGB32 image surface as 8-bit RGB (alpha dropped: frames are opaque).
std::vector<unsigned char> encode_png(cairo_surface_t* image, const PngSettings& settings = {});

// Writes the PNG of image to path through a temporary name (io/atomic_file.hpp); false
// with a message naming the path on failure.
bool write_png(cairo_surface_t* image, const std::string& path, std::string* error,
               const PngSettings& settings = {});

}  // namespace slamlab::render
