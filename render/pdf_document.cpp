#include "render/pdf_document.hpp"

#include <cairo-pdf.h>
#include <pango/pangocairo.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "io/atomic_file.hpp"
#include "render/cairo_util.hpp"
#include "render/style.hpp"

namespace slamlab::render {

namespace {

constexpr double kGapPt = 6.0;  // between blocks
constexpr double kCellPadPt = 2.5;
constexpr double kFooterPt = 24.0;  // footer band above the bottom margin's edge
const Rgba kMuted = Rgba::hex(0x666666);
const Rgba kRule = Rgba::hex(0xbbbbbb);
const Rgba kHeaderFill = Rgba::hex(0xeeeeee);

struct LayoutDeleter {
  void operator()(PangoLayout* layout) const { g_object_unref(layout); }
};
using LayoutPtr = std::unique_ptr<PangoLayout, LayoutDeleter>;

cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

struct ReadCursor {
  const std::string* bytes;
  std::size_t at = 0;
};
cairo_status_t read_bytes(void* closure, unsigned char* data, unsigned int length) {
  auto* cursor = static_cast<ReadCursor*>(closure);
  if (cursor->at + length > cursor->bytes->size()) return CAIRO_STATUS_READ_ERROR;
  std::memcpy(data, cursor->bytes->data() + cursor->at, length);
  cursor->at += length;
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

struct PdfDocument::Impl {
  std::string bytes;
  SurfacePtr surface;
  ContextPtr cr;
  PangoContext* pango = nullptr;
  std::string footer;
  bool finished = false;
  std::string error;

  ~Impl() {
    if (pango) g_object_unref(pango);
  }

  // A layout of `text` in DejaVu Sans at size_pt, wrapped at width_pt (<= 0: not wrapped).
  LayoutPtr layout(const std::string& text, double size_pt, double width_pt, bool bold = false,
                   PangoAlignment align = PANGO_ALIGN_LEFT) const {
    LayoutPtr l(pango_layout_new(pango));
    PangoFontDescription* font = pango_font_description_new();
    pango_font_description_set_family(font, "DejaVu Sans");
    pango_font_description_set_absolute_size(font, size_pt * PANGO_SCALE);
    pango_font_description_set_weight(font, bold ? PANGO_WEIGHT_BOLD : PANGO_WEIGHT_NORMAL);
    pango_layout_set_font_description(l.get(), font);
    pango_font_description_free(font);
    if (width_pt > 0) {
      pango_layout_set_width(l.get(), static_cast<int>(width_pt * PANGO_SCALE));
      pango_layout_set_wrap(l.get(), PANGO_WRAP_WORD_CHAR);
    }
    pango_layout_set_alignment(l.get(), align);
    pango_layout_set_text(l.get(), text.c_str(), -1);
    return l;
  }
  static double height(PangoLayout* l) {
    int w = 0, h = 0;
    pango_layout_get_size(l, &w, &h);
    return static_cast<double>(h) / PANGO_SCALE;
  }
  static double width(PangoLayout* l) {
    int w = 0, h = 0;
    pango_layout_get_size(l, &w, &h);
    return static_cast<double>(w) / PANGO_SCALE;
  }
  void show(PangoLayout* l, double x, double y, const Rgba& colour) {
    cairo_save(cr.get());
    set_colour(cr.get(), colour);
    cairo_move_to(cr.get(), x, y);
    pango_cairo_show_layout(cr.get(), l);
    cairo_new_path(cr.get());
    cairo_restore(cr.get());
  }
};

PdfDocument::PdfDocument(std::string footer) : impl_(std::make_unique<Impl>()) {
  impl_->footer = std::move(footer);
  impl_->surface.reset(cairo_pdf_surface_create_for_stream(append_bytes, &impl_->bytes,
                                                           kPageWidthPt, kPageHeightPt));
  // Fixed dates: the same document gives the same bytes.
  cairo_pdf_surface_set_metadata(impl_->surface.get(), CAIRO_PDF_METADATA_CREATE_DATE,
                                 "2000-01-01T00:00:00Z");
  cairo_pdf_surface_set_metadata(impl_->surface.get(), CAIRO_PDF_METADATA_MOD_DATE,
                                 "2000-01-01T00:00:00Z");
  cairo_pdf_surface_set_metadata(impl_->surface.get(), CAIRO_PDF_METADATA_CREATOR, "slamlab");
  cairo_pdf_surface_set_metadata(impl_->surface.get(), CAIRO_PDF_METADATA_TITLE,
                                 impl_->footer.c_str());
  impl_->cr = make_context(impl_->surface.get());
  impl_->pango = pango_cairo_create_context(impl_->cr.get());
  // Points are the page's units: a 9 pt font is 9 units high. Metrics unhinted, so the
  // layout does not depend on a device grid.
  pango_cairo_context_set_resolution(impl_->pango, 72.0);
  cairo_font_options_t* options = cairo_font_options_create();
  cairo_font_options_set_hint_metrics(options, CAIRO_HINT_METRICS_OFF);
  cairo_font_options_set_hint_style(options, CAIRO_HINT_STYLE_NONE);
  pango_cairo_context_set_font_options(impl_->pango, options);
  cairo_font_options_destroy(options);
}

PdfDocument::~PdfDocument() = default;

double PdfDocument::bottom() const { return kPageHeightPt - kMarginPt; }

void PdfDocument::finish_page() {
  cairo_t* cr = impl_->cr.get();
  const std::string text = impl_->footer + "  \u2014  page " + std::to_string(page_);
  LayoutPtr l = impl_->layout(text, 7.5, text_width(), false, PANGO_ALIGN_CENTER);
  impl_->show(l.get(), kMarginPt, bottom() + kFooterPt - Impl::height(l.get()), kMuted);
  cairo_show_page(cr);
}

void PdfDocument::new_page() {
  finish_page();
  ++page_;
  y_ = kMarginPt;
}

void PdfDocument::ensure_space(double height_pt) {
  if (y_ > kMarginPt && y_ + height_pt > bottom()) new_page();
}

void PdfDocument::heading(const std::string& text, int level) {
  const double size = level <= 1 ? 17.0 : level == 2 ? 13.0 : 10.5;
  LayoutPtr l = impl_->layout(text, size, text_width(), true);
  const double h = Impl::height(l.get());
  const double before = y_ > kMarginPt ? (level <= 2 ? 10.0 : 5.0) : 0.0;
  // A heading keeps at least a few lines of what follows on its page.
  ensure_space(before + h + 80.0);
  if (y_ > kMarginPt) y_ += before;
  impl_->show(l.get(), kMarginPt, y_, colours::kInk);
  y_ += h + (level <= 2 ? 4.0 : 2.0);
  if (level == 2) {
    cairo_t* cr = impl_->cr.get();
    set_colour(cr, kRule);
    cairo_set_line_width(cr, 0.6);
    cairo_move_to(cr, kMarginPt, y_);
    cairo_line_to(cr, kMarginPt + text_width(), y_);
    cairo_stroke(cr);
    y_ += 4.0;
  }
}

void PdfDocument::paragraph(const std::string& text, bool muted) {
  LayoutPtr l = impl_->layout(text, 9.0, text_width());
  // A paragraph taller than a page is split by lines.
  const int lines = pango_layout_get_line_count(l.get());
  PangoLayoutIter* iter = pango_layout_get_iter(l.get());
  double offset = 0.0;  // the layout's y of the first line on this page
  ensure_space(std::min(Impl::height(l.get()), 3 * 11.0));
  double top = y_;
  for (int i = 0; i < lines; ++i) {
    PangoRectangle logical;
    pango_layout_iter_get_line_extents(iter, nullptr, &logical);
    const double line_top = static_cast<double>(logical.y) / PANGO_SCALE;
    const double line_bottom = line_top + static_cast<double>(logical.height) / PANGO_SCALE;
    if (top + (line_bottom - offset) > bottom()) {
      // Show the lines so far, clipped, and go on with the rest on the next page.
      cairo_save(impl_->cr.get());
      cairo_rectangle(impl_->cr.get(), 0, top, kPageWidthPt, line_top - offset);
      cairo_clip(impl_->cr.get());
      impl_->show(l.get(), kMarginPt, top - offset, muted ? kMuted : colours::kInk);
      cairo_restore(impl_->cr.get());
      new_page();
      top = y_;
      offset = line_top;
    }
    pango_layout_iter_next_line(iter);
  }
  pango_layout_iter_free(iter);
  const double rest = Impl::height(l.get()) - offset;
  cairo_save(impl_->cr.get());
  cairo_rectangle(impl_->cr.get(), 0, top, kPageWidthPt, rest + 1.0);
  cairo_clip(impl_->cr.get());
  impl_->show(l.get(), kMarginPt, top - offset, muted ? kMuted : colours::kInk);
  cairo_restore(impl_->cr.get());
  y_ = top + rest + kGapPt;
}

void PdfDocument::alert(const std::string& text) {
  LayoutPtr l = impl_->layout(text, 9.0, text_width() - 12.0, true);
  const double h = Impl::height(l.get()) + 8.0;
  ensure_space(h);
  cairo_t* cr = impl_->cr.get();
  set_colour(cr, Rgba::hex(0xfdecea));
  cairo_rectangle(cr, kMarginPt, y_, text_width(), h);
  cairo_fill(cr);
  set_colour(cr, colours::kDiverged);
  cairo_rectangle(cr, kMarginPt, y_, 3.0, h);
  cairo_fill(cr);
  impl_->show(l.get(), kMarginPt + 8.0, y_ + 4.0, colours::kDiverged);
  y_ += h + kGapPt;
}

void PdfDocument::table(const PdfTable& t) {
  const std::size_t columns = t.header.size();
  if (columns == 0) return;
  auto align_of = [&](std::size_t c) {
    return c < t.align.size() ? t.align[c] : PdfTable::Align::kLeft;
  };
  // Natural column widths (widest cell, unwrapped), then shared out when they do not fit:
  // columns narrower than an even share keep their width, the others split the rest in
  // proportion to their natural width and wrap.
  std::vector<double> natural(columns, 0.0);
  auto measure = [&](const std::vector<std::string>& row, bool bold_row) {
    for (std::size_t c = 0; c < columns && c < row.size(); ++c) {
      const bool bold = bold_row || (c == 0 && t.first_column_bold);
      LayoutPtr l = impl_->layout(row[c], t.font_pt, -1, bold);
      natural[c] = std::max(natural[c], Impl::width(l.get()) + 2 * kCellPadPt + 0.5);
    }
  };
  measure(t.header, true);
  for (const auto& row : t.rows) measure(row, false);
  std::vector<double> widths = natural;
  double total = 0.0;
  for (double w : widths) total += w;
  if (total > text_width()) {
    std::vector<bool> fixed(columns, false);
    double available = text_width();
    std::size_t open = columns;
    for (bool changed = true; changed && open > 0;) {
      changed = false;
      const double share = available / static_cast<double>(open);
      for (std::size_t c = 0; c < columns; ++c) {
        if (!fixed[c] && natural[c] <= share) {
          fixed[c] = true;
          available -= natural[c];
          --open;
          changed = true;
        }
      }
    }
    double open_natural = 0.0;
    for (std::size_t c = 0; c < columns; ++c)
      if (!fixed[c]) open_natural += natural[c];
    for (std::size_t c = 0; c < columns; ++c) {
      if (!fixed[c]) widths[c] = std::max(20.0, available * natural[c] / open_natural);
    }
  }

  cairo_t* cr = impl_->cr.get();
  // Lays out a row's cells; returns the row's height.
  auto lay_row = [&](const std::vector<std::string>& row, bool header,
                     std::vector<LayoutPtr>* cells) {
    double h = 0.0;
    cells->clear();
    for (std::size_t c = 0; c < columns; ++c) {
      const bool bold = header || (c == 0 && t.first_column_bold);
      const PangoAlignment align =
          align_of(c) == PdfTable::Align::kRight ? PANGO_ALIGN_RIGHT : PANGO_ALIGN_LEFT;
      cells->push_back(impl_->layout(c < row.size() ? row[c] : "", t.font_pt,
                                     widths[c] - 2 * kCellPadPt, bold, align));
      h = std::max(h, Impl::height(cells->back().get()));
    }
    return h + 2 * kCellPadPt;
  };
  auto draw_row = [&](const std::vector<LayoutPtr>& cells, double h, bool header) {
    double x = kMarginPt;
    double table_width = 0.0;
    for (double w : widths) table_width += w;
    if (header) {
      set_colour(cr, kHeaderFill);
      cairo_rectangle(cr, kMarginPt, y_, table_width, h);
      cairo_fill(cr);
    }
    for (std::size_t c = 0; c < columns; ++c) {
      impl_->show(cells[c].get(), x + kCellPadPt, y_ + kCellPadPt, colours::kInk);
      x += widths[c];
    }
    set_colour(cr, header ? Rgba::hex(0x888888) : kRule);
    cairo_set_line_width(cr, header ? 0.6 : 0.3);
    cairo_move_to(cr, kMarginPt, y_ + h);
    cairo_line_to(cr, kMarginPt + table_width, y_ + h);
    cairo_stroke(cr);
    y_ += h;
  };
  std::vector<LayoutPtr> header_cells;
  const double header_h = lay_row(t.header, true, &header_cells);
  std::vector<LayoutPtr> cells;
  const double first_h = t.rows.empty() ? 0.0 : lay_row(t.rows[0], false, &cells);
  ensure_space(header_h + first_h);
  draw_row(header_cells, header_h, true);
  for (const auto& row : t.rows) {
    const double h = lay_row(row, false, &cells);
    if (y_ + h > bottom()) {
      new_page();
      draw_row(header_cells, header_h, true);
    }
    draw_row(cells, h, false);
  }
  y_ += kGapPt;
}

void PdfDocument::figure(const DrawFunction& draw, double width, double height,
                         const std::string& caption, double max_height_fraction) {
  if (width <= 0 || height <= 0) return;
  const double text_height = bottom() - kMarginPt;
  double scale = text_width() / width;
  scale = std::min(scale, text_height * max_height_fraction / height);
  const double w = width * scale, h = height * scale;
  LayoutPtr l = impl_->layout(caption, 8.0, text_width());
  const double caption_h = caption.empty() ? 0.0 : Impl::height(l.get()) + 3.0;
  ensure_space(h + caption_h);
  cairo_t* cr = impl_->cr.get();
  const double x = kMarginPt + (text_width() - w) / 2;
  cairo_save(cr);
  cairo_rectangle(cr, x, y_, w, h);
  cairo_clip(cr);
  cairo_translate(cr, x, y_);
  cairo_scale(cr, scale, scale);
  draw(cr, width, height);
  cairo_restore(cr);
  cairo_new_path(cr);
  y_ += h + 3.0;
  if (!caption.empty()) impl_->show(l.get(), kMarginPt, y_, kMuted);
  y_ += caption_h + kGapPt;
}

void PdfDocument::image_strip(const std::vector<std::string>& png_bytes,
                              const std::vector<std::string>& captions, int per_row) {
  if (png_bytes.empty()) return;
  per_row = std::max(1, per_row);
  const double gap = 6.0;
  const double cell_w = (text_width() - gap * (per_row - 1)) / per_row;
  cairo_t* cr = impl_->cr.get();
  for (std::size_t first = 0; first < png_bytes.size();
       first += static_cast<std::size_t>(per_row)) {
    const std::size_t last = std::min(png_bytes.size(), first + static_cast<std::size_t>(per_row));
    std::vector<SurfacePtr> images;
    double row_h = 0.0;
    for (std::size_t i = first; i < last; ++i) {
      ReadCursor cursor{&png_bytes[i]};
      SurfacePtr image(cairo_image_surface_create_from_png_stream(read_bytes, &cursor));
      if (cairo_surface_status(image.get()) != CAIRO_STATUS_SUCCESS) {
        images.emplace_back();
        continue;
      }
      const double iw = cairo_image_surface_get_width(image.get());
      const double ih = cairo_image_surface_get_height(image.get());
      row_h = std::max(row_h, ih * cell_w / iw);
      // The PDF keeps an image at its own resolution: reduce it to about 144 dpi first.
      const int target_w = static_cast<int>(std::lround(cell_w * 2.0));
      if (iw > target_w * 1.25) {
        const int target_h = std::max(1, static_cast<int>(std::lround(ih * target_w / iw)));
        SurfacePtr small = make_image_surface(target_w, target_h);
        ContextPtr scr = make_context(small.get());
        cairo_scale(scr.get(), target_w / iw, target_h / ih);
        cairo_set_source_surface(scr.get(), image.get(), 0, 0);
        cairo_pattern_set_filter(cairo_get_source(scr.get()), CAIRO_FILTER_GOOD);
        cairo_paint(scr.get());
        scr.reset();
        cairo_surface_flush(small.get());
        image = std::move(small);
      }
      images.push_back(std::move(image));
    }
    double caption_h = 0.0;
    std::vector<LayoutPtr> labels;
    for (std::size_t i = first; i < last; ++i) {
      labels.push_back(impl_->layout(i < captions.size() ? captions[i] : "", 7.5, cell_w, false,
                                     PANGO_ALIGN_CENTER));
      caption_h = std::max(caption_h, Impl::height(labels.back().get()));
    }
    ensure_space(row_h + caption_h + 2.0);
    for (std::size_t i = first; i < last; ++i) {
      const double x = kMarginPt + static_cast<double>(i - first) * (cell_w + gap);
      const SurfacePtr& image = images[i - first];
      if (image) {
        const double s = cell_w / cairo_image_surface_get_width(image.get());
        cairo_save(cr);
        cairo_translate(cr, x, y_);
        cairo_scale(cr, s, s);
        cairo_set_source_surface(cr, image.get(), 0, 0);
        cairo_paint(cr);
        cairo_restore(cr);
        set_colour(cr, kRule);
        cairo_set_line_width(cr, 0.4);
        cairo_rectangle(cr, x, y_, cell_w, cairo_image_surface_get_height(image.get()) * s);
        cairo_stroke(cr);
      }
      impl_->show(labels[i - first].get(), x, y_ + row_h + 2.0, kMuted);
    }
    y_ += row_h + caption_h + 2.0 + gap;
  }
  y_ += kGapPt - gap;
}

std::string PdfDocument::finish(std::string* error) {
  if (!impl_->finished) {
    finish_page();
    impl_->cr.reset();
    cairo_surface_finish(impl_->surface.get());
    impl_->finished = true;
    if (!surface_ok(impl_->surface.get(), &impl_->error)) impl_->bytes.clear();
  }
  if (impl_->bytes.empty() && error) *error = impl_->error.empty() ? "empty PDF" : impl_->error;
  return impl_->bytes;
}

bool PdfDocument::save(const std::string& path, std::string* error) {
  std::string reason;
  const std::string bytes = finish(&reason);
  if (bytes.empty()) {
    if (error) *error = "cannot write " + path + ": " + reason;
    return false;
  }
  return write_file_atomically(path, bytes, error);
}

}  // namespace slamlab::render
