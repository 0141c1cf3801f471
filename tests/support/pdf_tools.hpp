#pragma once

// poppler-utils (pdfinfo, pdffonts, pdftotext, pdfimages, pdftoppm) on a PDF file, for the
// tests of the PDF reports.

#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace slamlab::testing {

// The standard output of a shell command; *status its exit status.
inline std::string command_output(const std::string& command, int* status = nullptr) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return out;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
  const int raw = ::pclose(pipe);
  if (status) *status = raw;
  return out;
}

inline std::string quoted(const std::filesystem::path& path) { return "'" + path.string() + "'"; }

// "Pages:" of pdfinfo; -1 when missing.
inline int pdf_pages(const std::filesystem::path& pdf) {
  std::istringstream in(command_output("pdfinfo " + quoted(pdf) + " 2>&1"));
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Pages:", 0) == 0) return std::stoi(line.substr(6));
  }
  return -1;
}

// The text of pages first..last (0: to the end), laid out as on the page.
inline std::string pdf_text(const std::filesystem::path& pdf, int first = 1, int last = 0) {
  std::string command = "pdftotext -layout -f " + std::to_string(first);
  if (last > 0) command += " -l " + std::to_string(last);
  return command_output(command + " " + quoted(pdf) + " - 2>&1");
}

// The rows of pdffonts (after its two header lines), and the "emb" column of each.
struct PdfFont {
  std::string name;
  bool embedded = false;
};
inline std::vector<PdfFont> pdf_fonts(const std::filesystem::path& pdf) {
  std::istringstream in(command_output("pdffonts " + quoted(pdf) + " 2>&1"));
  std::vector<PdfFont> fonts;
  std::string line;
  std::getline(in, line);
  const std::size_t emb = line.find("emb");
  std::getline(in, line);  // the dashes
  while (std::getline(in, line)) {
    if (line.empty() || emb == std::string::npos || line.size() < emb + 3) continue;
    fonts.push_back({line.substr(0, line.find(' ')), line.substr(emb, 3) == "yes"});
  }
  return fonts;
}

// Raster images on pages first..last (pdfimages -list rows).
inline int pdf_image_count(const std::filesystem::path& pdf, int first, int last) {
  std::istringstream in(command_output("pdfimages -list -f " + std::to_string(first) + " -l " +
                                       std::to_string(last) + " " + quoted(pdf) + " 2>&1"));
  int rows = -2;  // two header lines
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) ++rows;
  }
  return rows < 0 ? 0 : rows;
}

// One page rendered in grey at `dpi` (pdftoppm, PGM read back).
struct GreyPage {
  int width = 0, height = 0;
  std::vector<unsigned char> pixels;  // row-major, 0 black .. 255 white
  unsigned char at(int x, int y) const {
    return pixels[static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                  static_cast<std::size_t>(x)];
  }
};
inline GreyPage pdf_page_grey(const std::filesystem::path& pdf, int page, int dpi) {
  const std::string pgm =
      command_output("pdftoppm -gray -r " + std::to_string(dpi) + " -f " + std::to_string(page) +
                     " -l " + std::to_string(page) + " " + quoted(pdf) + " 2>/dev/null");
  GreyPage grey;
  // "P5\nW H\n255\n" then the bytes.
  std::istringstream in(pgm);
  std::string magic;
  int max = 0;
  in >> magic >> grey.width >> grey.height >> max;
  in.get();
  if (magic != "P5" || max != 255 || grey.width <= 0 || grey.height <= 0) return {};
  const std::size_t n =
      static_cast<std::size_t>(grey.width) * static_cast<std::size_t>(grey.height);
  const std::size_t start = static_cast<std::size_t>(in.tellg());
  if (pgm.size() < start + n) return {};
  grey.pixels.assign(pgm.begin() + static_cast<std::ptrdiff_t>(start),
                     pgm.begin() + static_cast<std::ptrdiff_t>(start + n));
  return grey;
}

}  // namespace slamlab::testing
