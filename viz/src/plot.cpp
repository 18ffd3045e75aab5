#include "render_window.hpp"

#include <tnav/viz/plot.hpp>

#include <vtkAxis.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkPlotPoints.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkRenderer.h>
#include <vtkTable.h>
#include <vtkTextProperty.h>

#include <fmt/format.h>

#include <array>
#include <cmath>

namespace tnav::viz
{
namespace
{

// Okabe-Ito on white: blue, vermillion, bluish green, orange, reddish purple, sky blue, yellow.
constexpr std::array<std::array<unsigned char, 3>, 7> kSeriesColours{{
  {0, 114, 178}, {213, 94, 0}, {0, 158, 115}, {230, 159, 0}, {204, 121, 167}, {86, 180, 233}, {240, 228, 66}}};

void check(const LinePlot& plot)
{
  if (plot.y_range
    && (!std::isfinite((*plot.y_range)[0]) || !std::isfinite((*plot.y_range)[1])
      || !((*plot.y_range)[0] < (*plot.y_range)[1]) || (plot.log_y && !((*plot.y_range)[0] > 0))))
  {
    throw Error(fmt::format("plot '{}': y range [{}, {}] is not a range (expected finite min < max{})", plot.title,
      (*plot.y_range)[0], (*plot.y_range)[1], plot.log_y ? ", min > 0 on a logarithmic axis" : ""));
  }
  for (const PlotSeries& s : plot.series)
  {
    if (s.x.size() != s.y.size())
    {
      throw Error(fmt::format("plot '{}': series '{}' has {} x values and {} y values (expected as many of each)",
        plot.title, s.name, s.x.size(), s.y.size()));
    }
    for (std::size_t i = 0; i < s.x.size(); ++i)
    {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]))
      {
        throw Error(fmt::format("plot '{}': series '{}' point {} is not finite", plot.title, s.name, i));
      }
      if (plot.log_y && !(s.y[i] > 0))
      {
        throw Error(fmt::format("plot '{}': series '{}' point {} has y = {} on a logarithmic axis (expected > 0)",
          plot.title, s.name, i, s.y[i]));
      }
    }
  }
}

void style_axis(vtkAxis* axis, const std::string& title)
{
  axis->SetTitle(title);
  axis->GetTitleProperties()->SetFontSize(18);
  axis->GetTitleProperties()->SetBold(0);
  axis->GetLabelProperties()->SetFontSize(15);
  axis->GetGridPen()->SetColor(215, 215, 215);
}

} // namespace

void write_line_plot(const LinePlot& plot, const std::filesystem::path& png, ImageSize size)
{
  check(plot);
  std::string method;
  vtkSmartPointer<vtkRenderWindow> window = detail::make_offscreen_window(size, &method);
  vtkNew<vtkContextView> view;
  view->SetRenderWindow(window);
  view->GetRenderer()->SetBackground(1, 1, 1);

  vtkNew<vtkChartXY> chart;
  view->GetScene()->AddItem(chart);
  chart->SetTitle(plot.title);
  chart->GetTitleProperties()->SetFontSize(20);
  chart->SetShowLegend(true);
  chart->GetLegend()->GetLabelProperties()->SetFontSize(15);
  chart->GetLegend()->SetHorizontalAlignment(vtkChartLegend::LEFT);
  chart->GetLegend()->SetVerticalAlignment(vtkChartLegend::TOP);
  style_axis(chart->GetAxis(vtkAxis::BOTTOM), plot.x_title);
  style_axis(chart->GetAxis(vtkAxis::LEFT), plot.y_title);
  chart->GetAxis(vtkAxis::LEFT)->SetLogScale(plot.log_y);
  if (plot.y_range)
  {
    chart->GetAxis(vtkAxis::LEFT)->SetBehavior(vtkAxis::FIXED);
    chart->GetAxis(vtkAxis::LEFT)->SetRange((*plot.y_range)[0], (*plot.y_range)[1]);
  }

  std::vector<vtkSmartPointer<vtkTable>> tables;
  for (std::size_t k = 0; k < plot.series.size(); ++k)
  {
    const PlotSeries& s = plot.series[k];
    auto table = vtkSmartPointer<vtkTable>::New();
    vtkNew<vtkDoubleArray> x;
    x->SetName("x");
    vtkNew<vtkDoubleArray> y;
    y->SetName(s.name.empty() ? fmt::format("series {}", k + 1).c_str() : s.name.c_str());
    table->AddColumn(x);
    table->AddColumn(y);
    table->SetNumberOfRows(static_cast<vtkIdType>(s.x.size()));
    for (std::size_t i = 0; i < s.x.size(); ++i)
    {
      table->SetValue(static_cast<vtkIdType>(i), 0, s.x[i]);
      table->SetValue(static_cast<vtkIdType>(i), 1, s.y[i]);
    }
    const bool points = s.style == PlotStyle::points;
    vtkPlot* line = chart->AddPlot(points ? vtkChart::POINTS : vtkChart::LINE);
    line->SetInputData(table, 0, 1);
    const auto& c = kSeriesColours[k % kSeriesColours.size()];
    line->SetColor(c[0], c[1], c[2], 255);
    line->SetWidth(points ? 1.0F : 2.5F);
    if (auto* marks = vtkPlotPoints::SafeDownCast(line); marks != nullptr && points)
    {
      marks->SetMarkerStyle(k % 2 == 0 ? vtkPlotPoints::CIRCLE : vtkPlotPoints::DIAMOND);
      marks->SetMarkerSize(9.0F);
    }
    tables.push_back(table);
  }
  window->SetSize(size.width, size.height);
  window->Render();
  detail::write_png(window, png);
}

} // namespace tnav::viz
