#pragma once
/// @file
/// Plots as inline SVG for the survey report (report.cpp): a scatter, bars or lines on linear axes
/// with tick labels at round numbers. Text only, so a report holds them with no image to load and
/// a browser prints them sharp.

#include <string>
#include <vector>

namespace tnav::ops
{

enum class SvgMark
{
  points, ///< a scatter: one dot a point
  line,   ///< the points joined in order
  bars,   ///< one bar a point, from zero up to y
};

struct SvgSeries
{
  std::string name; ///< the legend entry
  std::vector<double> x;
  std::vector<double> y;
  std::vector<std::string> labels; ///< optional, one a point: its tooltip (`<title>`)
};

struct SvgPlot
{
  std::string title;
  std::string x_title; ///< with its unit, e.g. "range (m)"
  std::string y_title;
  SvgMark mark = SvgMark::points;
  std::vector<SvgSeries> series;
  int width = 720;
  int height = 360;
};

/// The plot as one `<svg>` element (its `id` attribute `id`). Non-finite points are left out; a
/// plot with no finite point says so in its frame. Every text is escaped.
[[nodiscard]] std::string svg_plot(const SvgPlot& plot, const std::string& id);

/// Round tick values covering [lo, hi], about `target` of them (1, 2 or 5 times a power of ten
/// apart). lo == hi gives a span around it.
[[nodiscard]] std::vector<double> nice_ticks(double lo, double hi, int target = 6);

/// `text` with &, <, >, " and ' as HTML/XML entities.
[[nodiscard]] std::string html_escape(const std::string& text);

} // namespace tnav::ops
