// Internal to amflat_report: the text and number formatting shared by the SVG writers
// (svg_plot.cpp, scene_view.cpp). Locale-independent, deterministic.
#pragma once

#include <charconv>
#include <cstddef>
#include <string>

namespace amflat::svg {

// Escapes markup characters; bytes that would make the document ill-formed (control characters,
// invalid UTF-8) become U+FFFD, since a browser refuses to render an ill-formed SVG at all.
// Okabe-Ito: distinguishable under the common colour-vision deficiencies. Yellow comes last
// because it is faint on white.
const char* palette_color(std::size_t index);

std::string xml_escape(const std::string& text);

// Code points, for estimating text widths (there is no font metrics here).
std::size_t display_length(const std::string& text);

// std::to_chars, unlike printf, ignores the locale: a German locale must not produce "12,5".
std::string to_chars_string(double value, std::chars_format format, int precision);

// "12.50" -> "12.5", "3.00" -> "3", "2.50e-05" -> "2.5e-05".
std::string strip_trailing_zeros(const std::string& text);

// Pixel coordinates rounded to 0.01 px: finer than any display, and it keeps the files small.
std::string px(double value);

// A clipPath id for the rectangle, unique within an HTML page that inlines several figures:
// derived from the rectangle (FNV-1a), so the output stays deterministic, and figures that do
// share an id share the very same rectangle, which is harmless.
std::string clip_id(double x, double y, double width, double height);

// ` name="value"` with the value escaped.
std::string attr(const char* name, const std::string& value);

// <line .../> and <text ...>content</text>, each on its own line; `extra` is appended verbatim
// to the attributes (start it with a space).
void line(std::string& out, double x1, double y1, double x2, double y2, const std::string& extra);
void text(std::string& out, double x, double y, const std::string& content, const std::string& extra);

}  // namespace amflat::svg
