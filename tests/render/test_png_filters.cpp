// The PNG encoder's row filters on every pixel of images whose widths leave each remainder
// of the four-pixel steps (and noise, so that every byte of every filter is exercised).

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>

#include <unistd.h>

#include "render/cairo_util.hpp"
#include "render/png_writer.hpp"

namespace slamlab::render {
namespace {

TEST(PngFilters, EveryFilterAndWidthDecodesToTheSamePixels) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("slamlab_png_filters_" + std::to_string(::getpid()) + ".png");
  std::mt19937_64 random(7);
  for (const int width : {1, 3, 4, 5, 6, 7, 8, 13, 64}) {
    const int height = 9;
    SurfacePtr image(cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height));
    ASSERT_EQ(cairo_surface_status(image.get()), CAIRO_STATUS_SUCCESS);
    unsigned char* data = cairo_image_surface_get_data(image.get());
    const int stride = cairo_image_surface_get_stride(image.get());
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        // Some rows repeat the one above and some pixels their left neighbour, as in frames.
        std::uint32_t p = static_cast<std::uint32_t>(random()) & 0xffffffu;
        if (y % 3 == 1) std::memcpy(&p, data + (y - 1) * stride + 4 * x, 4);
        if (x % 4 == 2) std::memcpy(&p, data + y * stride + 4 * (x - 1), 4);
        std::memcpy(data + y * stride + 4 * x, &p, 4);
      }
    }
    cairo_surface_mark_dirty(image.get());
    for (const int filter : {0, 1, 2}) {
      std::string error;
      ASSERT_TRUE(write_png(image.get(), path.string(), &error, PngSettings{2, filter})) << error;
      SurfacePtr decoded(cairo_image_surface_create_from_png(path.c_str()));
      ASSERT_EQ(cairo_surface_status(decoded.get()), CAIRO_STATUS_SUCCESS);
      ASSERT_EQ(cairo_image_surface_get_width(decoded.get()), width);
      const unsigned char* got = cairo_image_surface_get_data(decoded.get());
      const int got_stride = cairo_image_surface_get_stride(decoded.get());
      for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
          std::uint32_t want = 0, have = 0;
          std::memcpy(&want, data + y * stride + 4 * x, 4);
          std::memcpy(&have, got + y * got_stride + 4 * x, 4);
          ASSERT_EQ(want & 0xffffffu, have & 0xffffffu)
              << "width " << width << " filter " << filter << " at " << x << "," << y;
        }
      }
    }
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace slamlab::render
