#include "svg_format.hpp"

#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <system_error>

namespace amflat::svg {

const char* palette_color(std::size_t index) {
  static const char* const kPalette[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                         "#E69F00", "#56B4E9", "#000000", "#F0E442"};
  return kPalette[index % (sizeof kPalette / sizeof kPalette[0])];
}

namespace {

// Length of the valid UTF-8 sequence of an XML character starting at s[i], or 0 when invalid.
std::size_t xml_char_length(const std::string& s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char lead = byte(i);
  if (lead < 0x80) return (lead >= 0x20 || lead == '\t' || lead == '\n' || lead == '\r') ? 1 : 0;
  std::size_t n = 0;
  std::uint32_t min = 0;
  if ((lead & 0xE0) == 0xC0) {
    n = 2, min = 0x80;
  } else if ((lead & 0xF0) == 0xE0) {
    n = 3, min = 0x800;
  } else if ((lead & 0xF8) == 0xF0) {
    n = 4, min = 0x10000;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  std::uint32_t code = lead & (0x7Fu >> n);
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    code = (code << 6) | (byte(i + k) & 0x3Fu);
  }
  const bool overlong_or_out_of_range = code < min || code > 0x10FFFF;
  const bool not_an_xml_char = (code >= 0xD800 && code <= 0xDFFF) || code == 0xFFFE || code == 0xFFFF;
  return overlong_or_out_of_range || not_an_xml_char ? 0 : n;
}

}  // namespace

// Escapes markup characters; bytes that would make the document ill-formed (control characters,
// invalid UTF-8) become U+FFFD, since a browser refuses to render an ill-formed SVG at all.
std::string xml_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = xml_char_length(text, i);
    if (n == 0) {
      out += "\xEF\xBF\xBD";
      ++i;
      continue;
    }
    switch (text[i]) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out.append(text, i, n);
    }
    i += n;
  }
  return out;
}

// Code points, for estimating text widths (there is no font metrics here).
std::size_t display_length(const std::string& text) {
  std::size_t n = 0;
  for (const char c : text) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return n;
}

// ---- numbers --------------------------------------------------------------------------------

// std::to_chars, unlike printf, ignores the locale: a German locale must not produce "12,5".
std::string to_chars_string(double value, std::chars_format format, int precision) {
  char buffer[400];  // fixed notation of |value| <= 1e300 with a few decimals fits
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value, format, precision);
  if (result.ec != std::errc()) throw std::logic_error("svg: number does not fit the format buffer");
  return std::string(buffer, result.ptr);
}

// "12.50" -> "12.5", "3.00" -> "3", "2.50e-05" -> "2.5e-05".
std::string strip_trailing_zeros(const std::string& text) {
  const std::size_t e = text.find('e');
  std::string mantissa = text.substr(0, e);
  const std::string exponent = e == std::string::npos ? "" : text.substr(e);
  if (mantissa.find('.') != std::string::npos) {
    mantissa.erase(mantissa.find_last_not_of('0') + 1);
    if (mantissa.back() == '.') mantissa.pop_back();
  }
  return mantissa + exponent;
}

// Pixel coordinates rounded to 0.01 px: finer than any display, and it keeps the files small.
std::string px(double value) {
  const std::string text = strip_trailing_zeros(to_chars_string(value, std::chars_format::fixed, 2));
  return text == "-0" ? "0" : text;
}

std::string clip_id(double x, double y, double width, double height) {
  const std::string key = px(x) + " " + px(y) + " " + px(width) + " " + px(height);
  std::uint64_t hash = 14695981039346656037ULL;
  for (const char c : key) hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(hash));
  return std::string("amflat-clip-") + buffer;
}

std::string attr(const char* name, const std::string& value) {
  return std::string(" ") + name + "=\"" + xml_escape(value) + "\"";
}

void line(std::string& out, double x1, double y1, double x2, double y2, const std::string& extra) {
  out += "<line x1=\"" + px(x1) + "\" y1=\"" + px(y1) + "\" x2=\"" + px(x2) + "\" y2=\"" + px(y2) + "\"" + extra +
         "/>\n";
}

void text(std::string& out, double x, double y, const std::string& content, const std::string& extra) {
  out += "<text x=\"" + px(x) + "\" y=\"" + px(y) + "\"" + extra + ">" + xml_escape(content) + "</text>\n";
}

}  // namespace amflat::svg
