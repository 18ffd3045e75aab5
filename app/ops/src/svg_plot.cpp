#include "svg_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace tnav::ops
{

std::string html_escape(const std::string& text)
{
  std::string out;
  out.reserve(text.size());
  for (const char c : text)
  {
    switch (c)
    {
    case '&': out += "&amp;"; break;
    case '<': out += "&lt;"; break;
    case '>': out += "&gt;"; break;
    case '"': out += "&quot;"; break;
    case '\'': out += "&#39;"; break;
    default: out += c;
    }
  }
  return out;
}

std::vector<double> nice_ticks(double lo, double hi, int target)
{
  if (!(hi > lo))
  {
    const double pad = lo == 0 ? 1.0 : std::abs(lo) * 0.1;
    lo -= pad;
    hi += pad;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (const double m : {1.0, 2.0, 5.0, 10.0})
  {
    step = m * power;
    if (step >= raw)
    {
      break;
    }
  }
  std::vector<double> ticks;
  for (double v = std::floor(lo / step) * step; v <= hi + step * 1e-9; v += step)
  {
    ticks.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  if (ticks.front() > lo)
  {
    ticks.insert(ticks.begin(), ticks.front() - step);
  }
  if (ticks.back() < hi)
  {
    ticks.push_back(ticks.back() + step);
  }
  return ticks;
}

namespace
{

constexpr std::array<const char*, 6> kColours = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b"};

std::string tick_text(double v, double step)
{
  const int digits = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  return fmt::format("{:.{}f}", v, std::clamp(digits, 0, 6));
}

} // namespace

std::string svg_plot(const SvgPlot& plot, const std::string& id)
{
  const double left = 72;
  const double right = 16;
  const double top = 40;
  const double bottom = 52;
  const double w = plot.width - left - right;
  const double h = plot.height - top - bottom;
  double x_lo = std::numeric_limits<double>::infinity();
  double x_hi = -x_lo;
  double y_lo = plot.mark == SvgMark::bars ? 0.0 : x_lo;
  double y_hi = plot.mark == SvgMark::bars ? 0.0 : -x_lo;
  std::size_t finite = 0;
  for (const SvgSeries& s : plot.series)
  {
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
    {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
      {
        x_lo = std::min(x_lo, s.x[i]);
        x_hi = std::max(x_hi, s.x[i]);
        y_lo = std::min(y_lo, s.y[i]);
        y_hi = std::max(y_hi, s.y[i]);
        ++finite;
      }
    }
  }
  std::string out = fmt::format(
    "<svg id=\"{}\" class=\"plot\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {} {}\" width=\"{}\" height=\"{}\" "
    "role=\"img\" aria-label=\"{}\">\n",
    html_escape(id), plot.width, plot.height, plot.width, plot.height, html_escape(plot.title));
  out += fmt::format("<rect x=\"0\" y=\"0\" width=\"{}\" height=\"{}\" fill=\"#fff\"/>\n", plot.width, plot.height);
  out += fmt::format("<text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">{}</text>\n",
    plot.width / 2.0, html_escape(plot.title));
  out += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#444\"/>\n", left, top, w, h);
  if (finite == 0)
  {
    out += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"13\" fill=\"#666\">no data</text>\n",
      left + w / 2, top + h / 2);
    return out + "</svg>\n";
  }
  if (plot.mark == SvgMark::bars)
  {
    x_lo -= 0.5;
    x_hi += 0.5;
  }
  const std::vector<double> xt = nice_ticks(x_lo, x_hi);
  const std::vector<double> yt = nice_ticks(y_lo, y_hi);
  const double x0 = plot.mark == SvgMark::bars ? x_lo : xt.front();
  const double x1 = plot.mark == SvgMark::bars ? x_hi : xt.back();
  const double y0 = yt.front();
  const double y1 = yt.back();
  const auto px = [&](double v) { return left + (v - x0) / (x1 - x0) * w; };
  const auto py = [&](double v) { return top + h - (v - y0) / (y1 - y0) * h; };
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (const double v : xt)
  {
    if (v < x0 - 1e-9 * xstep || v > x1 + 1e-9 * xstep || (plot.mark == SvgMark::bars && v != std::round(v)))
    {
      continue;
    }
    out += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#ddd\"/>"
                       "<text x=\"{0:.1f}\" y=\"{3:.1f}\" text-anchor=\"middle\" font-size=\"11\">{4}</text>\n",
      px(v), top, top + h, top + h + 15, tick_text(v, xstep));
  }
  for (const double v : yt)
  {
    out += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"#ddd\"/>"
                       "<text x=\"{3:.1f}\" y=\"{4:.1f}\" text-anchor=\"end\" font-size=\"11\">{5}</text>\n",
      left, py(v), left + w, left - 6, py(v) + 4, tick_text(v, ystep));
  }
  out += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"12\">{}</text>\n", left + w / 2,
    plot.height - 12, html_escape(plot.x_title));
  out += fmt::format("<text x=\"16\" y=\"{0}\" text-anchor=\"middle\" font-size=\"12\" transform=\"rotate(-90 16 {0})\">{1}</text>\n",
    top + h / 2, html_escape(plot.y_title));
  const std::size_t n_series = plot.series.size();
  for (std::size_t k = 0; k < n_series; ++k)
  {
    const SvgSeries& s = plot.series[k];
    const char* colour = kColours[k % kColours.size()];
    std::string path;
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
    {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]))
      {
        continue;
      }
      const std::string tip = i < s.labels.size() ? fmt::format("<title>{}</title>", html_escape(s.labels[i])) : "";
      if (plot.mark == SvgMark::points)
      {
        out += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3.5\" fill=\"{}\">{}</circle>\n", px(s.x[i]),
          py(s.y[i]), colour, tip);
      }
      else if (plot.mark == SvgMark::bars)
      {
        const double bw = std::max(1.0, 0.8 * w / (x1 - x0) / static_cast<double>(n_series));
        const double bx = px(s.x[i]) - 0.4 * w / (x1 - x0) + static_cast<double>(k) * bw;
        const double top_y = py(std::max(0.0, s.y[i]));
        const double bottom_y = py(std::min(0.0, s.y[i]));
        out += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"{}\">{}</rect>\n", bx,
          top_y, bw, std::max(0.5, bottom_y - top_y), colour, tip);
      }
      else
      {
        path += fmt::format("{}{:.1f},{:.1f}", path.empty() ? "M" : " L", px(s.x[i]), py(s.y[i]));
      }
    }
    if (!path.empty())
    {
      out += fmt::format("<path d=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.6\"/>\n", path, colour);
    }
    if (n_series > 1 || !s.name.empty())
    {
      const double ly = top + 14 + 16 * static_cast<double>(k);
      out += fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"10\" height=\"10\" fill=\"{}\"/>"
                         "<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"11\">{}</text>\n",
        left + w - 170, ly - 9, colour, left + w - 155, ly, html_escape(s.name));
    }
  }
  return out + "</svg>\n";
}

} // namespace tnav::ops
