#pragma once
/// @file
/// Line plots and scatters written to PNG with VTK's charts, off-screen (for `tnav simulate paper`'s figures).
/// No VTK here.

#include <tnav/viz/render.hpp>

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace tnav::viz
{

/// How a series is drawn.
enum class PlotStyle
{
  line,   ///< the points joined in order: a quantity along x (a curve, a time series)
  points, ///< a scatter: one mark a point, nothing joined (values of separate things, e.g. targets)
};

/// One named series of points (x[i], y[i]).
struct PlotSeries
{
  std::string name; ///< the legend entry, e.g. "paper's conditions, heading 0.2 deg"
  std::vector<double> x;
  std::vector<double> y;
  PlotStyle style = PlotStyle::line;
};

/// A figure: axis titles carry their units, e.g. "range (m)".
struct LinePlot
{
  std::string title;
  std::string x_title;
  std::string y_title;
  std::vector<PlotSeries> series;
  bool log_y = false; ///< logarithmic y axis (every y must then be > 0)
  /// A fixed y axis range {min, max} (min < max, both finite), e.g. to leave room above the data
  /// for the legend (top left); empty: fitted to the data.
  std::optional<std::array<double, 2>> y_range;
};

/// Renders `plot` off-screen (the same EGL or X11 way as snapshots) and writes it to `png`.
/// Throws tnav::Error when a series' x and y differ in length, holds a non-finite value, or
/// log_y meets y <= 0; RenderError when nothing can render or the file cannot be written.
void write_line_plot(const LinePlot& plot, const std::filesystem::path& png, ImageSize size = {1000, 650});

} // namespace tnav::viz
