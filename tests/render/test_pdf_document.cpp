// The PDF document builder through poppler: A4 pages, every font embedded, a long table
// broken across pages with its header on each, vector figures (no raster image) with ink
// where they were drawn, a frame strip as raster images, the same calls giving the same
// bytes; and the numbers for a reader.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "record/number_text.hpp"
#include "render/cairo_util.hpp"
#include "render/pdf_document.hpp"
#include "render/png_writer.hpp"
#include "support/pdf_tools.hpp"
#include "support/temp_dir.hpp"

namespace slamlab::render {
namespace {

namespace fs = std::filesystem;
using namespace slamlab::testing;

class PdfDocumentTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = fresh_test_dir("slamlab_pdf_"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// A document with a 150-row table, a vector figure and a strip of 4 images.
std::string sample_document(int* pages) {
  PdfDocument doc("sample document");
  doc.heading("Sample", 1);
  doc.paragraph(
      "A paragraph long enough to wrap over more than one line of the page, so that "
      "the layout by Pango is used for real and not just one line of text.");
  PdfTable t;
  t.header = {"row", "value [m]", "note"};
  t.align = {PdfTable::Align::kRight, PdfTable::Align::kRight, PdfTable::Align::kLeft};
  for (int i = 0; i < 150; ++i) {
    t.rows.push_back(
        {"r" + std::to_string(i), format_fixed(i * 0.125, 3), "text " + std::to_string(i)});
  }
  doc.table(t);
  doc.new_page();
  doc.heading("Figure", 2);
  doc.figure(
      [](cairo_t* cr, double w, double h) {
        set_colour(cr, Rgba::hex(0xffffff));
        cairo_paint(cr);
        set_colour(cr, Rgba::hex(0x000000));
        cairo_set_line_width(cr, 8.0);
        cairo_move_to(cr, 0.05 * w, 0.5 * h);
        cairo_line_to(cr, 0.95 * w, 0.5 * h);
        cairo_stroke(cr);
      },
      800, 400, "A horizontal line across the figure.");
  std::vector<std::string> pngs, captions;
  for (int k = 0; k < 4; ++k) {
    SurfacePtr image = make_image_surface(640, 360);
    ContextPtr cr = make_context(image.get());
    cairo_set_source_rgb(cr.get(), 0.2 * k, 0.5, 0.8);
    cairo_paint(cr.get());
    cr.reset();
    const std::vector<unsigned char> png = encode_png(image.get(), PngSettings{6, 2});
    pngs.emplace_back(png.begin(), png.end());
    captions.push_back("frame " + std::to_string(k));
  }
  doc.new_page();
  doc.image_strip(pngs, captions, 3);
  std::string error;
  std::string bytes = doc.finish(&error);
  EXPECT_FALSE(bytes.empty()) << error;
  *pages = doc.page_count();
  return bytes;
}

TEST_F(PdfDocumentTest, PagesFontsTableFigureAndStrip) {
  int pages = 0;
  const std::string bytes = sample_document(&pages);
  const fs::path pdf = dir_ / "sample.pdf";
  std::ofstream(pdf, std::ios::binary) << bytes;
  ASSERT_GE(pages, 4);  // the table needs at least two pages, then figure and strip
  EXPECT_EQ(pdf_pages(pdf), pages);
  const std::string info =
      command_output("pdfinfo -f 1 -l " + std::to_string(pages) + " " + quoted(pdf));
  std::size_t a4 = 0;
  for (std::size_t at = 0; (at = info.find("595.276 x 841.89 pts (A4)", at)) != std::string::npos;
       ++at)
    ++a4;
  EXPECT_EQ(a4, static_cast<std::size_t>(pages)) << info;

  const std::vector<PdfFont> fonts = pdf_fonts(pdf);
  ASSERT_FALSE(fonts.empty());
  for (const PdfFont& f : fonts) EXPECT_TRUE(f.embedded) << f.name;

  // Every row once, in order; the header at the top of each page the table covers.
  const std::string text = pdf_text(pdf);
  std::size_t at = 0;
  for (int i = 0; i < 150; ++i) {
    const std::string cell = "r" + std::to_string(i) + " ";
    at = text.find(cell, at);
    ASSERT_NE(at, std::string::npos) << cell;
  }
  int table_pages = 0;
  for (int p = 1; p <= pages - 2; ++p) {
    const std::string page = pdf_text(pdf, p, p);
    if (page.find("text ") == std::string::npos) continue;
    ++table_pages;
    EXPECT_NE(page.find("value [m]"), std::string::npos) << "page " << p;
    EXPECT_NE(page.find("page " + std::to_string(p)), std::string::npos) << "page " << p;
  }
  EXPECT_GE(table_pages, 2);
  EXPECT_NE(text.find("18.625"), std::string::npos);  // row 149: 149 * 0.125

  // The figure page: vector only, its line drawn across the text width.
  const int figure_page = pages - 1;
  EXPECT_EQ(pdf_image_count(pdf, figure_page, figure_page), 0);
  const GreyPage grey = pdf_page_grey(pdf, figure_page, 50);
  ASSERT_GT(grey.width, 0);
  int widest_dark_run = 0;
  for (int y = 0; y < grey.height; ++y) {
    int run = 0;
    for (int x = 0; x < grey.width; ++x) {
      run = grey.at(x, y) < 80 ? run + 1 : 0;
      widest_dark_run = std::max(widest_dark_run, run);
    }
  }
  EXPECT_GT(widest_dark_run, grey.width * 6 / 10);  // 90% of the 83% text width

  // The strip: the images are raster, reduced to the cells' resolution.
  EXPECT_EQ(pdf_image_count(pdf, pages, pages), 4);
  const std::string list = command_output("pdfimages -list -f " + std::to_string(pages) + " -l " +
                                          std::to_string(pages) + " " + quoted(pdf));
  EXPECT_EQ(list.find(" 640 "), std::string::npos) << list;
}

TEST_F(PdfDocumentTest, SameCallsGiveTheSameBytes) {
  int pages_a = 0, pages_b = 0;
  const std::string a = sample_document(&pages_a);
  const std::string b = sample_document(&pages_b);
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_NE(a.find("/CreationDate (20000101000000Z)"), std::string::npos);  // fixed, not now
}

TEST(NumberText, VarianceShownAsTheWrittenStandardDeviationSquared) {
  EXPECT_EQ(format_variance(0.05 * 0.05), "0.05^2");
  EXPECT_NE(format_double(0.05 * 0.05), "0.0025");  // why: 0.0025000000000000005
  for (const double written :
       {0.001, 0.002, 0.005, 0.01, 0.02, 0.03, 0.05, 0.1, 0.3, 0.7, 0.8, 1.5, 2.0, 1e-4, 3e-5}) {
    EXPECT_EQ(format_variance(written * written), format_double(written) + "^2") << written;
  }
  EXPECT_EQ(format_variance(0.0), "0");
}

TEST(NumberText, SignificantAndFixedDigits) {
  EXPECT_EQ(format_significant(0.012101, 4), "0.01210");
  EXPECT_EQ(format_significant(25.4327, 4), "25.43");
  EXPECT_EQ(format_significant(1234.6, 4), "1235");
  EXPECT_EQ(format_significant(3.0, 4), "3.000");
  EXPECT_EQ(format_significant(0.0, 4), "0");
  EXPECT_EQ(format_significant(std::nan(""), 4), "nan");
  EXPECT_EQ(format_fixed(0.4005088792053695, 3), "0.401");
  EXPECT_EQ(format_fixed(-0.0004, 3), "0.000");
  EXPECT_EQ(format_fixed(-1.25, 2), "-1.25");
}

}  // namespace
}  // namespace slamlab::render
