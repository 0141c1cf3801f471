#pragma once

// A PDF document builder: A4 pages on Cairo's PDF surface, text laid out by Pango
// (headings, paragraphs, tables that break across pages with their header row repeated),
// vector figures drawn by the same Cairo code as the PNG/SVG figures, strips of raster
// images, page numbers. Blocks are placed top to bottom as they are added; a block that
// does not fit on what is left of the page starts a new one. Knows nothing of runs: the run
// report and the Monte Carlo report are both written through it.
//
// The same calls give the same bytes: the creation date is fixed, fonts are embedded as
// subsets, and nothing depends on the time or the machine's locale.

#include <cairo.h>

#include <memory>
#include <string>
#include <vector>

#include "render/surfaces.hpp"

namespace slamlab::render {

struct PdfTable {
  enum class Align { kLeft, kRight };
  std::vector<std::string> header;  // one per column; repeated at the top of each page
  std::vector<Align> align;         // per column; missing columns: left
  std::vector<std::vector<std::string>> rows;
  double font_pt = 8.0;
  bool first_column_bold = false;
};

class PdfDocument {
 public:
  // `footer` is printed at the bottom of every page beside "page N".
  explicit PdfDocument(std::string footer);
  ~PdfDocument();
  PdfDocument(const PdfDocument&) = delete;
  PdfDocument& operator=(const PdfDocument&) = delete;

  // Level 1 (title), 2 (section) or 3 (subsection). Never left alone at the foot of a page.
  void heading(const std::string& text, int level);
  // Plain text (no markup), wrapped to the text width.
  void paragraph(const std::string& text, bool muted = false);
  // A warning line in red on a light background (a filter that diverged).
  void alert(const std::string& text);
  void table(const PdfTable& table);
  // A vector figure: `draw` paints a canvas of width x height units, scaled to fit the text
  // width (and at most max_height_fraction of the page's text height), with a caption.
  void figure(const DrawFunction& draw, double width, double height, const std::string& caption,
              double max_height_fraction = 0.6);
  // PNG images (bytes) in rows of `per_row`, each with its caption beneath.
  void image_strip(const std::vector<std::string>& png_bytes,
                   const std::vector<std::string>& captions, int per_row);
  void new_page();

  int page_count() const { return page_; }
  // Finishes the document and writes it atomically to path. Fails with the reason.
  bool save(const std::string& path, std::string* error);
  // Finishes the document and returns its bytes (empty on error, with the reason).
  std::string finish(std::string* error);

  // A4 in points, and the margins.
  static constexpr double kPageWidthPt = 595.2756;   // 210 mm
  static constexpr double kPageHeightPt = 841.8898;  // 297 mm
  static constexpr double kMarginPt = 48.0;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int page_ = 1;
  double y_ = kMarginPt;  // top of the next block

  double text_width() const { return kPageWidthPt - 2 * kMarginPt; }
  double bottom() const;
  void ensure_space(double height_pt);
  void finish_page();
};

}  // namespace slamlab::render
