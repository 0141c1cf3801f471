#pragma once

// PNG encoding of opaque Cairo image surfaces. Cairo's own writer uses libpng's default
// zlib level and adaptive filtering (25 to 45 ms a 1280x720 frame here); frames are mostly
// flat colour, which the "up" filter and a fast deflate level pack nearly as small in a
// fraction of the time (measured in bench/bench_render.cpp). Levels 1 to 3 are zlib's
// (fastest on flat colour), 4 to 12 libdeflate's (zlib's level 9 size at a fifth of its time).

#include <cairo.h>

#include <string>
#include <vector>

namespace slamlab::render {

struct PngSettings {
  int level = 2;   // 1 (fastest) .. 12 (smallest)
  int filter = 2;  // PNG filter for every row: 0 none, 1 sub, 2 up
};

// Encodes an RGB24 or ARGB32 image surface as 8-bit RGB (alpha dropped: frames are opaque).
// The bytes depend only on the pixels and the settings.
std::vector<unsigned char> encode_png(cairo_surface_t* image, const PngSettings& settings = {});

// The pixels of an RGB24 or ARGB32 image surface as packed R, G, B bytes, row after row
// (alpha dropped), into *rgb (resized to 3 * width * height). False for no image data.
bool pack_rgb(cairo_surface_t* image, std::vector<unsigned char>* rgb);

// Writes the PNG of image to path through a temporary name (io/atomic_file.hpp); false
// with a message naming the path on failure.
bool write_png(cairo_surface_t* image, const std::string& path, std::string* error,
               const PngSettings& settings = {});

}  // namespace slamlab::render
