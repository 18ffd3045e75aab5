// Line plots to PNG with VTK's charts.

#include "image_compare.hpp"

#include <tnav/viz/plot.hpp>

#include <gtest/gtest.h>

#include <cmath>

namespace tnav::viz
{
namespace
{

LinePlot error_against_range()
{
  LinePlot plot;
  plot.title = "Target error against range";
  plot.x_title = "range (m)";
  plot.y_title = "horizontal error, 1 sigma (m)";
  PlotSeries paper{"paper's conditions (heading 0.2 deg, pitch 0.1 deg)", {}, {}};
  PlotSeries calibrated{"after calibration (heading 0.05 deg)", {}, {}};
  for (int r = 100; r <= 2000; r += 100)
  {
    paper.x.push_back(r);
    paper.y.push_back(std::hypot(0.2 * 1.4142, r * 0.2 * 3.14159265 / 180));
    calibrated.x.push_back(r);
    calibrated.y.push_back(std::hypot(0.2 * 1.4142, r * 0.05 * 3.14159265 / 180));
  }
  plot.series = {paper, calibrated};
  return plot;
}

TEST(Plot, WritesALinePlotThatMatchesItsBaseline)
{
  const auto dir = test::temp_dir("plot");
  const auto png = dir / "error_against_range.png";
  write_line_plot(error_against_range(), png, {800, 500});
  ASSERT_TRUE(std::filesystem::exists(png));
  const std::string failure = test::compare_to_baseline(png, "plot_error_against_range_800.png");
  EXPECT_TRUE(failure.empty()) << failure;
  std::filesystem::remove_all(dir);
}

TEST(Plot, WritesAScatterThatMatchesItsBaseline)
{
  // Separate targets' errors against range: marks only, none joined (a line would invent an order).
  LinePlot plot;
  plot.title = "Targets: error against range";
  plot.x_title = "slant range (m)";
  plot.y_title = "3D position error (m)";
  PlotSeries before{"before calibration", {}, {}, PlotStyle::points};
  PlotSeries after{"after calibration", {}, {}, PlotStyle::points};
  for (int k = 0; k < 12; ++k)
  {
    const double r = 150 + 73.0 * ((k * 7) % 12);
    before.x.push_back(r);
    before.y.push_back(0.3 + r * 0.2 * 3.14159265 / 180 * (0.8 + 0.04 * (k % 5)));
    after.x.push_back(r);
    after.y.push_back(0.05 + r * 1.5e-4 * (1 + 0.1 * (k % 3)));
  }
  plot.series = {before, after};
  const auto dir = test::temp_dir("plot-scatter");
  const auto png = dir / "scatter.png";
  write_line_plot(plot, png, {800, 500});
  const std::string failure = test::compare_to_baseline(png, "plot_scatter_800.png");
  EXPECT_TRUE(failure.empty()) << failure;
  std::filesystem::remove_all(dir);
}

TEST(Plot, BadSeriesAreRefused)
{
  const auto dir = test::temp_dir("plot-bad");
  LinePlot plot = error_against_range();
  plot.series[0].y.pop_back();
  EXPECT_THROW(write_line_plot(plot, dir / "x.png"), Error);
  plot = error_against_range();
  plot.series[1].y[3] = std::nan("");
  EXPECT_THROW(write_line_plot(plot, dir / "x.png"), Error);
  plot = error_against_range();
  plot.log_y = true;
  plot.series[0].y[0] = 0;
  EXPECT_THROW(write_line_plot(plot, dir / "x.png"), Error);
  plot = error_against_range();
  plot.y_range = std::array<double, 2>{2, 1};
  EXPECT_THROW(write_line_plot(plot, dir / "x.png"), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));
  std::filesystem::remove_all(dir);
}

TEST(Plot, AnEmptyPlotStillRenders)
{
  const auto dir = test::temp_dir("plot-empty");
  LinePlot plot;
  plot.title = "nothing yet";
  plot.x_title = "time (s)";
  plot.y_title = "residual (m)";
  write_line_plot(plot, dir / "empty.png", {400, 300});
  EXPECT_TRUE(std::filesystem::exists(dir / "empty.png"));
  std::filesystem::remove_all(dir);
}

} // namespace
} // namespace tnav::viz
