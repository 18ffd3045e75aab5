// SceneView's overlays (scene_view_parts.hpp): the grid and its labels, the axes, the north arrow,
// the scale bar, the info panel, the legend and the balloon.
#include "scene_view_parts.hpp"

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkAxesActor.h>
#include <vtkCamera.h>
#include <vtkCaptionActor2D.h>
#include <vtkCellArray.h>
#include <vtkCoordinate.h>
#include <vtkFloatArray.h>
#include <vtkIntArray.h>
#include <vtkLabeledDataMapper.h>
#include <vtkLegendBoxActor.h>
#include <vtkMatrix4x4.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRegularPolygonSource.h>
#include <vtkRenderer.h>
#include <vtkStringArray.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace tnav::viz::detail
{
namespace
{

vtkSmartPointer<vtkTextActor> make_text(int font_size)
{
  auto t = vtkSmartPointer<vtkTextActor>::New();
  vtkTextProperty* p = t->GetTextProperty();
  p->SetFontSize(font_size);
  set_colour(p, palette::text);
  p->SetFontFamilyToArial();
  return t;
}

void style_panel(vtkTextProperty* p)
{
  p->SetBackgroundColor(0.03, 0.04, 0.06);
  p->SetBackgroundOpacity(0.72);
  p->SetFrame(1);
  p->SetFrameColor(0.35, 0.38, 0.44);
  p->SetFrameWidth(1);
}

// A filled regular polygon (legend symbols).
vtkSmartPointer<vtkPolyData> polygon_symbol(int sides, bool filled)
{
  vtkNew<vtkRegularPolygonSource> source;
  source->SetNumberOfSides(sides);
  source->SetRadius(0.5);
  source->SetGeneratePolygon(filled);
  source->SetGeneratePolyline(!filled);
  source->Update();
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->DeepCopy(source->GetOutput());
  return poly;
}

vtkSmartPointer<vtkPolyData> line_symbol()
{
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(-0.5, 0, 0);
  points->InsertNextPoint(0.5, 0, 0);
  vtkNew<vtkCellArray> lines;
  const vtkIdType ids[2] = {0, 1};
  lines->InsertNextCell(2, ids);
  poly->SetPoints(points);
  poly->SetLines(lines);
  return poly;
}

} // namespace

void SceneView::build_grid()
{
  const double s = grid_spacing_;
  const double x0 = (std::floor(bounds_[0] / s) - 1) * s;
  const double x1 = (std::ceil(bounds_[1] / s) + 1) * s;
  const double y0 = (std::floor(bounds_[2] / s) - 1) * s;
  const double y1 = (std::ceil(bounds_[3] / s) + 1) * s;
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  auto line = [&](double ax, double ay, double bx, double by) {
    const vtkIdType a = points->InsertNextPoint(ax, ay, ground_);
    const vtkIdType c = points->InsertNextPoint(bx, by, ground_);
    const vtkIdType ids[2] = {a, c};
    lines->InsertNextCell(2, ids);
  };
  const int nx = static_cast<int>(std::lround((x1 - x0) / s));
  const int ny = static_cast<int>(std::lround((y1 - y0) / s));
  for (int i = 0; i <= nx; ++i)
  {
    line(x0 + i * s, y0, x0 + i * s, y1);
  }
  for (int j = 0; j <= ny; ++j)
  {
    line(x0, y0 + j * s, x1, y0 + j * s);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetLines(lines);
  grid_actor_ = make_actor(poly);
  set_colour(grid_actor_->GetProperty(), palette::grid);
  grid_actor_->GetProperty()->SetOpacity(0.55);
  grid_actor_->GetProperty()->LightingOff();
  grid_actor_->PickableOff();
  renderer_->AddActor(grid_actor_);

  // Coordinate labels along the south and west edges, every line or every other one.
  const int step_x = nx > 10 ? 2 : 1;
  const int step_y = ny > 10 ? 2 : 1;
  vtkNew<vtkPoints> label_points;
  vtkNew<vtkStringArray> text;
  text->SetName("text");
  for (int i = 1; i < nx; i += step_x)
  {
    const double e = x0 + i * s;
    label_points->InsertNextPoint(e, y0, ground_);
    text->InsertNextValue(fmt::format("E {}{}", e < 0 ? "-" : "", format_distance(std::abs(e))));
  }
  for (int j = 1; j < ny; j += step_y)
  {
    const double n = y0 + j * s;
    label_points->InsertNextPoint(x0, n, ground_);
    text->InsertNextValue(fmt::format("N {}{}", n < 0 ? "-" : "", format_distance(std::abs(n))));
  }
  // Drawn each frame: only the ones on the ground in front of the camera (update_grid_labels).
  for (vtkIdType k = 0; k < label_points->GetNumberOfPoints(); ++k)
  {
    double q[3];
    label_points->GetPoint(k, q);
    grid_label_at_.emplace_back(q[0], q[1], q[2]);
    grid_label_text_.push_back(text->GetValue(k));
  }
  grid_label_poly_ = vtkSmartPointer<vtkPolyData>::New();
  grid_label_poly_->SetPoints(vtkNew<vtkPoints>());
  vtkNew<vtkLabeledDataMapper> mapper;
  mapper->SetInputData(grid_label_poly_);
  mapper->SetLabelModeToLabelFieldData();
  mapper->SetFieldDataName("text");
  vtkTextProperty* p = mapper->GetLabelTextProperty();
  p->SetFontSize(12);
  p->SetColor(0.62, 0.66, 0.72);
  p->SetBold(0);
  p->SetItalic(0);
  p->SetShadow(0);
  p->SetJustificationToCentered();
  p->SetVerticalJustificationToTop();
  grid_labels_ = vtkSmartPointer<vtkActor2D>::New();
  grid_labels_->SetMapper(mapper);
  grid_labels_->PickableOff();
  renderer_->AddActor2D(grid_labels_);
}

void SceneView::build_axes()
{
  axes_ = vtkSmartPointer<vtkAxesActor>::New();
  axes_->SetTotalLength(grid_spacing_, grid_spacing_, grid_spacing_);
  axes_->SetXAxisLabelText("E");
  axes_->SetYAxisLabelText("N");
  axes_->SetZAxisLabelText("U");
  axes_->SetShaftTypeToLine();
  axes_->SetNormalizedTipLength(0.12, 0.12, 0.12);
  axes_->SetNormalizedShaftLength(0.88, 0.88, 0.88);
  axes_->SetConeRadius(0.25);
  for (vtkCaptionActor2D* caption :
    {axes_->GetXAxisCaptionActor2D(), axes_->GetYAxisCaptionActor2D(), axes_->GetZAxisCaptionActor2D()})
  {
    vtkTextProperty* p = caption->GetCaptionTextProperty();
    p->SetFontSize(16);
    p->SetBold(1);
    p->SetItalic(0);
    p->SetShadow(0);
    set_colour(p, palette::text);
    caption->GetTextActor()->SetTextScaleModeToNone();
  }
  vtkNew<vtkMatrix4x4> at_ground;
  at_ground->SetElement(2, 3, ground_);
  axes_->SetUserMatrix(at_ground);
  axes_->PickableOff();
  renderer_->AddActor(axes_);
}

void SceneView::build_overlays()
{
  // North arrow: a 2D arrow turned with the projection of the north axis (top right).
  north_poly_ = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPolyDataMapper2D> north_mapper;
  north_mapper->SetInputData(north_poly_);
  north_actor_ = vtkSmartPointer<vtkActor2D>::New();
  north_actor_->SetMapper(north_mapper);
  north_actor_->GetProperty()->SetColor(palette::text.r, palette::text.g, palette::text.b);
  renderer_->AddActor2D(north_actor_);
  north_text_ = make_text(18);
  north_text_->GetTextProperty()->SetBold(1);
  north_text_->GetTextProperty()->SetJustificationToCentered();
  north_text_->GetTextProperty()->SetVerticalJustificationToCentered();
  north_text_->SetInput("N");
  renderer_->AddActor2D(north_text_);

  // Scale bar (bottom left), its length a round number of metres at the view's centre.
  scale_poly_ = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPolyDataMapper2D> scale_mapper;
  scale_mapper->SetInputData(scale_poly_);
  scale_actor_ = vtkSmartPointer<vtkActor2D>::New();
  scale_actor_->SetMapper(scale_mapper);
  scale_actor_->GetProperty()->SetColor(palette::text.r, palette::text.g, palette::text.b);
  scale_actor_->GetProperty()->SetLineWidth(2);
  renderer_->AddActor2D(scale_actor_);
  scale_text_ = make_text(14);
  scale_text_->GetTextProperty()->SetJustificationToCentered();
  renderer_->AddActor2D(scale_text_);

  info_ = make_text(16);
  info_->GetTextProperty()->SetVerticalJustificationToTop();
  info_->GetTextProperty()->SetLineSpacing(1.15);
  style_panel(info_->GetTextProperty());
  info_->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  info_->GetPositionCoordinate()->SetValue(0.012, 0.982);
  renderer_->AddActor2D(info_);

  balloon_ = make_text(14);
  style_panel(balloon_->GetTextProperty());
  balloon_->GetTextProperty()->SetFrameColor(palette::selected.r, palette::selected.g, palette::selected.b);
  balloon_->GetTextProperty()->SetVerticalJustificationToBottom();
  balloon_->VisibilityOff();
  renderer_->AddActor2D(balloon_);
}

void SceneView::build_legend()
{
  struct Entry
  {
    vtkSmartPointer<vtkPolyData> symbol;
    std::string text;
    Colour colour;
  };
  std::vector<Entry> entries;
  const bool any_calibrated = std::any_of(data_.targets.begin(), data_.targets.end(),
    [](const SceneTarget& t) { return t.state == TargetState::calibrated; });
  const bool any_covariance = std::any_of(
    data_.targets.begin(), data_.targets.end(), [](const SceneTarget& t) { return t.covariance_enu.has_value(); });
  if (several_sessions())
  {
    // One entry a session: its observers, targets, lines of sight and tracks are in its colour.
    for (std::size_t k = 0; k < data_.sessions.size(); ++k)
    {
      const SceneSession& s = data_.sessions[k];
      entries.push_back({polygon_symbol(24, true), fmt::format("{} ({})", s.name, s.file), colour_of_session(k)});
    }
  }
  else if (!data_.observers.empty())
  {
    entries.push_back({polygon_symbol(3, true), "observer (heading)", palette::observer});
  }
  if (!data_.references.empty())
  {
    entries.push_back({polygon_symbol(4, true), "reference point", palette::reference});
  }
  if (!several_sessions())
  {
    entries.push_back({polygon_symbol(24, true), "target, raw", palette::raw});
  }
  if (any_calibrated && !several_sessions())
  {
    entries.push_back({polygon_symbol(24, true), "target, calibrated", palette::calibrated});
  }
  entries.push_back({polygon_symbol(24, true), "target, selected", palette::selected});
  // What is switched off is not in the legend: it shows what the picture shows.
  if (!data_.targets.empty() && !data_.observers.empty() && options_.lines_of_sight)
  {
    entries.push_back(
      {line_symbol(), several_sessions() ? "line of sight (its session's colour)" : "line of sight", palette::sight});
    legend_blocked_ = std::any_of(blocked_at_.begin(), blocked_at_.end(), [](const auto& b) { return b.has_value(); });
    if (legend_blocked_)
    {
      entries.push_back({line_symbol(), "line of sight below terrain", palette::blocked});
    }
  }
  legend_ellipsoid_entry_ = -1;
  legend_disc_entry_ = -1;
  if (any_covariance && options_.ellipsoids)
  {
    legend_ellipsoid_entry_ = static_cast<int>(entries.size());
    const Colour symbol = several_sessions() ? palette::sight : palette::raw;
    entries.push_back({polygon_symbol(24, false), ellipsoid_legend_text(), symbol});
    legend_disc_entry_ = static_cast<int>(entries.size());
    entries.push_back({polygon_symbol(24, true), disc_legend_text(), symbol});
  }
  if (!data_.tracks.empty())
  {
    entries.push_back(several_sessions()
                        ? Entry{line_symbol(), "track (its session's colour)", palette::sight}
                        : Entry{line_symbol(), "track (violet early, yellow late)", Colour{0.129, 0.569, 0.549}});
  }
  if (data_.ground)
  {
    const bool image = !data_.ground->rgb.empty();
    entries.push_back({polygon_symbol(4, true),
      data_.ground->terrain ? (image ? "ground: terrain, imagery" : "ground: terrain") : "ground: imagery (flat)",
      Colour{0.45, 0.62, 0.35}});
  }
  if (legend_)
  {
    renderer_->RemoveActor2D(legend_);
  }
  legend_ = vtkSmartPointer<vtkLegendBoxActor>::New();
  legend_->SetNumberOfEntries(static_cast<int>(entries.size()));
  for (std::size_t i = 0; i < entries.size(); ++i)
  {
    double c[3] = {entries[i].colour.r, entries[i].colour.g, entries[i].colour.b};
    legend_->SetEntry(static_cast<int>(i), entries[i].symbol, entries[i].text.c_str(), c);
  }
  legend_->UseBackgroundOn();
  legend_->SetBackgroundColor(0.03, 0.04, 0.06);
  legend_->SetBackgroundOpacity(0.72);
  legend_->BorderOn();
  legend_->GetProperty()->SetColor(0.35, 0.38, 0.44);
  legend_->ScalarVisibilityOff();
  legend_->GetEntryTextProperty()->SetFontSize(14);
  legend_->GetEntryTextProperty()->SetBold(0);
  legend_->GetEntryTextProperty()->SetItalic(0);
  legend_->GetEntryTextProperty()->SetShadow(0);
  set_colour(legend_->GetEntryTextProperty(), palette::text);
  // Fixed pixel size: about 21 px per entry and 260 px wide, at the lower right.
  const double w = std::min(0.4, 260.0 / size_.width);
  const double h = std::min(0.6, 21.0 * static_cast<double>(entries.size()) / size_.height);
  legend_->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  legend_->GetPositionCoordinate()->SetValue(0.99 - w, 0.015);
  legend_->GetPosition2Coordinate()->SetCoordinateSystemToNormalizedViewport();
  legend_->GetPosition2Coordinate()->SetValue(w, h);
  legend_->PickableOff();
  renderer_->AddActor2D(legend_);
}

std::string SceneView::disc_legend_text() const
{
  return exaggeration_ > 1 ? fmt::format("CE90 on the ground, x{:g}", exaggeration_) : std::string("CE90 on the ground");
}

std::string SceneView::ellipsoid_legend_text() const
{
  const std::string what = options_.ellipsoid_scale == EllipsoidScale::p90 ? "error ellipsoid, 90 %" : "error ellipsoid, 1 sigma";
  return exaggeration_ > 1 ? fmt::format("{}, x{:g}", what, exaggeration_) : what;
}

void SceneView::update_exaggeration(double px_per_m)
{
  if (!(px_per_m > 0) || !std::isfinite(px_per_m) || !(ellipsoid_axis_median_ > 0))
  {
    return;
  }
  const double wanted_px = 4.5 * kTargetRadiusPx; // the target spheres are screen-sized
  const double needed = wanted_px / (ellipsoid_axis_median_ * px_per_m);
  // The smallest of 1, 2, 5 x 10^n at or above what is needed.
  double e = 1;
  for (double decade = 1; e < needed && decade < 1e9; decade *= 10)
  {
    for (const double m : {1.0, 2.0, 5.0})
    {
      e = m * decade;
      if (e >= needed)
      {
        break;
      }
    }
  }
  if (e == exaggeration_)
  {
    return;
  }
  exaggeration_ = e;
  refresh_ellipsoids();
  if (legend_ellipsoid_entry_ >= 0)
  {
    legend_->SetEntryString(legend_ellipsoid_entry_, ellipsoid_legend_text().c_str());
  }
  if (legend_disc_entry_ >= 0)
  {
    legend_->SetEntryString(legend_disc_entry_, disc_legend_text().c_str());
  }
}

void SceneView::set_balloon(std::optional<std::size_t> target, const std::string& text)
{
  balloon_target_ = target;
  balloon_->SetInput(text.c_str());
  balloon_->SetVisibility(target.has_value() && target < data_.targets.size());
}

std::string SceneView::info_text() const
{
  std::size_t calibrated = 0;
  for (std::size_t i = 0; i < data_.targets.size(); ++i)
  {
    calibrated += data_.targets[i].state == TargetState::calibrated && !target_raw_[i] ? 1 : 0;
  }
  const Geodetic o = frame_.origin();
  std::string counts = fmt::format("{} target{} ({} calibrated, {} raw)", data_.targets.size(),
    data_.targets.size() == 1 ? "" : "s", calibrated, data_.targets.size() - calibrated);
  if (data_.targets_in_session > data_.targets.size())
  {
    counts = fmt::format("{} of {} targets drawn ({} calibrated, {} raw)", data_.targets.size(),
      data_.targets_in_session, calibrated, data_.targets.size() - calibrated);
  }
  counts += fmt::format(", {} reference point{}, {} station{}", data_.references.size(),
    data_.references.size() == 1 ? "" : "s", data_.observers.size(), data_.observers.size() == 1 ? "" : "s");
  if (!data_.tracks.empty())
  {
    counts += fmt::format(", {} track{}", data_.tracks.size(), data_.tracks.size() == 1 ? "" : "s");
  }
  if (data_.targets_in_session > data_.targets.size())
  {
    counts += fmt::format("\ndrawn  {}", data_.thinned);
  }
  std::string blocked;
  std::size_t n_blocked = 0;
  for (std::size_t i = 0; i < blocked_at_.size(); ++i)
  {
    if (blocked_at_[i] && ++n_blocked <= 3)
    {
      blocked += fmt::format("{}{} at {:.0f} m", n_blocked == 1 ? "" : ", ", data_.targets[i].name, *blocked_at_[i]);
    }
  }
  if (n_blocked > 0)
  {
    counts += fmt::format("\nline of sight blocked by terrain  {}{}", blocked,
      n_blocked > 3 ? fmt::format(" and {} more", n_blocked - 3) : std::string());
  }
  // An empty session has no frame yet: its origin is the first observer position to come.
  const bool empty = data_.targets.empty() && data_.references.empty() && data_.observers.empty();
  const std::string origin = empty ? std::string("ENU origin  none yet (the session's first observer position)")
                                   : fmt::format("ENU origin  {:.7f}°{} {:.7f}°{} h {:.2f} m", std::abs(o.lat),
                                       o.lat < 0 ? "S" : "N", std::abs(o.lon), o.lon < 0 ? "W" : "E", o.h);
  std::string session = data_.session.empty() ? "(unnamed)" : data_.session;
  std::string calibration = data_.calibration;
  if (several_sessions())
  {
    // "sessions  2: A (a.gpkg), B (b.gpkg)", and a calibration line for each.
    session.clear();
    calibration.clear();
    for (const SceneSession& s : data_.sessions)
    {
      session += fmt::format("{}{} ({})", session.empty() ? "" : ", ", s.name, s.file);
      calibration += fmt::format("\n  {}: {}", s.name, s.calibration);
    }
    return fmt::format("sessions  {}: {}\n{}\ncalibration{}{}\n{}\ngrid {}   view {}{}", data_.sessions.size(), session,
      counts, calibration, options_.raw ? " (showing raw positions)" : "", origin, format_distance(grid_spacing_),
      to_string(options_.view),
      data_.targets.size() > kGlyphTargetLimit ? "   (targets as points)"
      : data_.targets.size() > kLabelTargetLimit ? "   (labels: selected targets)"
                                                 : "");
  }
  return fmt::format("session  {}\n{}\ncalibration  {}{}\n{}\ngrid {}   view {}{}",
    session, counts, calibration,
    options_.raw ? " (showing raw positions)" : "", origin, format_distance(grid_spacing_), to_string(options_.view),
    data_.targets.size() > kGlyphTargetLimit ? "   (targets as points)"
    : data_.targets.size() > kLabelTargetLimit ? "   (labels: selected targets)"
                                               : "");
}

void SceneView::refresh_info()
{
  info_->SetInput(info_text().c_str());
}

void SceneView::update_screen_overlays()
{
  const int* size = renderer_->GetSize();
  const double w = size[0];
  const double h = size[1];
  vtkCamera* camera = renderer_->GetActiveCamera();
  double fp[3];
  camera->GetFocalPoint(fp);
  const Vector3 focal(fp[0], fp[1], fp[2]);

  // North arrow.
  {
    const double cx = w - 60;
    const double cy = h - 70;
    double angle = std::numbers::pi / 2;
    const auto a = display_of(focal);
    const auto b = display_of(focal + Vector3(0, grid_spacing_, 0));
    if (a && b && std::hypot((*b)[0] - (*a)[0], (*b)[1] - (*a)[1]) > 1e-3)
    {
      angle = std::atan2((*b)[1] - (*a)[1], (*b)[0] - (*a)[0]);
    }
    const double ux = std::cos(angle);
    const double uy = std::sin(angle);
    const double vx = -uy;
    const double vy = ux;
    const double len = 30;
    vtkNew<vtkPoints> p;
    p->InsertNextPoint(cx + ux * len, cy + uy * len, 0);                            // tip
    p->InsertNextPoint(cx - ux * len * 0.6 + vx * 12, cy - uy * len * 0.6 + vy * 12, 0); // left
    p->InsertNextPoint(cx - ux * len * 0.25, cy - uy * len * 0.25, 0);                  // notch
    p->InsertNextPoint(cx - ux * len * 0.6 - vx * 12, cy - uy * len * 0.6 - vy * 12, 0); // right
    vtkNew<vtkCellArray> poly;
    const vtkIdType left[3] = {0, 1, 2};
    const vtkIdType right[3] = {0, 2, 3};
    poly->InsertNextCell(3, left);
    poly->InsertNextCell(3, right);
    north_poly_->SetPoints(p);
    north_poly_->SetPolys(poly);
    north_poly_->Modified();
    north_text_->SetDisplayPosition(
      static_cast<int>(std::lround(cx + ux * (len + 14))), static_cast<int>(std::lround(cy + uy * (len + 14))));
    // The arrow turns within a circle of its length; the N beyond its tip.
    north_rect_ = ScreenRect{cx - len - 24, cy - len - 24, cx + len + 24, cy + len + 24};
  }

  // Scale bar: pixels per metre along the screen's horizontal at the focal point.
  {
    double dop[3];
    double up[3];
    camera->GetDirectionOfProjection(dop);
    camera->GetViewUp(up);
    const Vector3 right = Vector3(dop[0], dop[1], dop[2]).cross(Vector3(up[0], up[1], up[2])).normalized();
    const auto a = display_of(focal);
    const auto b = display_of(focal + right * grid_spacing_);
    scale_bar_metres_ = 0;
    scale_rect_.reset();
    vtkNew<vtkPoints> p;
    vtkNew<vtkCellArray> lines;
    if (a && b)
    {
      const double px_per_m = std::hypot((*b)[0] - (*a)[0], (*b)[1] - (*a)[1]) / grid_spacing_;
      if (options_.ellipsoids)
      {
        update_exaggeration(px_per_m);
      }
      if (px_per_m > 0 && std::isfinite(px_per_m))
      {
        scale_bar_metres_ = nice_floor(200 / px_per_m);
        const double len = scale_bar_metres_ * px_per_m;
        const double x0 = 24;
        const double y0 = 30;
        auto seg = [&](double ax, double ay, double bx, double by) {
          const vtkIdType i0 = p->InsertNextPoint(ax, ay, 0);
          const vtkIdType i1 = p->InsertNextPoint(bx, by, 0);
          const vtkIdType ids[2] = {i0, i1};
          lines->InsertNextCell(2, ids);
        };
        seg(x0, y0, x0 + len, y0);
        seg(x0, y0 - 6, x0, y0 + 6);
        seg(x0 + len, y0 - 6, x0 + len, y0 + 6);
        seg(x0 + len / 2, y0 - 3, x0 + len / 2, y0 + 3);
        scale_text_->SetInput(format_distance(scale_bar_metres_).c_str());
        scale_text_->SetDisplayPosition(static_cast<int>(std::lround(x0 + len / 2)), static_cast<int>(y0 + 8));
        // The bar, its ticks and its text above it (font 14: some 18 px high).
        scale_rect_ = ScreenRect{x0 - 4, y0 - 8, x0 + len + 4, y0 + 28};
      }
    }
    scale_poly_->SetPoints(p);
    scale_poly_->SetLines(lines);
    scale_poly_->Modified();
    scale_text_->SetVisibility(scale_bar_metres_ > 0);
  }

  update_glyph_scales();
  place_balloon(w, h);
  update_labels(w, h);
  update_grid_labels(w, h);
}

void SceneView::update_glyph_scales()
{
  auto scale = [this](vtkPolyData* poly, double px) {
    if (poly == nullptr || poly->GetPoints() == nullptr)
    {
      return;
    }
    const vtkIdType n = poly->GetNumberOfPoints();
    vtkNew<vtkFloatArray> s;
    s->SetName("scale");
    s->SetNumberOfTuples(n);
    for (vtkIdType i = 0; i < n; ++i)
    {
      double q[3];
      poly->GetPoint(i, q);
      s->SetValue(i, static_cast<float>(px * metres_per_pixel(Vector3(q[0], q[1], q[2]))));
    }
    poly->GetPointData()->AddArray(s);
    poly->Modified();
  };
  if (glyphs_)
  {
    scale(targets_poly_, kTargetRadiusPx);
  }
  scale(halo_poly_, kHaloRadiusPx);
  scale(reference_poly_, kReferenceSidePx);
  scale(observer_poly_, kObserverConePx);
}

std::optional<ScreenRect> SceneView::text_rect(vtkTextActor* actor) const
{
  if (actor == nullptr || actor->GetVisibility() == 0 || actor->GetInput() == nullptr || *actor->GetInput() == '\0' ||
      renderer_->GetRenderWindow() == nullptr)
  {
    return std::nullopt;
  }
  double b[4];
  actor->GetBoundingBox(renderer_, b);
  if (!(b[1] > b[0]) || !(b[3] > b[2]))
  {
    return std::nullopt;
  }
  // VTK 9.1 places the box at the position's raw value, whatever its coordinate system: an actor
  // placed in normalized viewport coordinates (the info panel, the stream's health) came out at the
  // lower left corner. Moved to where the position is on the display.
  vtkCoordinate* at = actor->GetPositionCoordinate();
  const double* raw = at->GetValue();
  const int* shown = at->GetComputedDisplayValue(renderer_);
  const double dx = shown[0] - raw[0];
  const double dy = shown[1] - raw[1];
  return ScreenRect{b[0] + dx, b[2] + dy, b[1] + dx, b[3] + dy};
}

std::optional<ScreenRect> SceneView::info_rect() const
{
  return text_rect(info_);
}

std::optional<ScreenRect> SceneView::balloon_rect() const
{
  return balloon_rect_;
}

std::vector<ScreenRect> SceneView::panel_rects() const
{
  std::vector<ScreenRect> out;
  if (const auto r = text_rect(info_))
  {
    out.push_back(*r);
  }
  for (vtkTextActor* p : panels_)
  {
    if (const auto r = text_rect(p))
    {
      out.push_back(*r);
    }
  }
  if (legend_ && legend_->GetVisibility() != 0)
  {
    const int* a = legend_->GetPositionCoordinate()->GetComputedDisplayValue(renderer_);
    const int* b = legend_->GetPosition2Coordinate()->GetComputedDisplayValue(renderer_);
    out.push_back(ScreenRect{static_cast<double>(a[0]), static_cast<double>(a[1]), static_cast<double>(b[0]),
      static_cast<double>(b[1])});
  }
  return out;
}

void SceneView::place_balloon(double w, double h)
{
  balloon_rect_.reset();
  if (!balloon_target_ || *balloon_target_ >= target_enu_.size() || balloon_->GetInput() == nullptr)
  {
    return;
  }
  const auto d = display_of(target_enu_[*balloon_target_]);
  balloon_->SetVisibility(d.has_value());
  if (!d)
  {
    return;
  }
  balloon_->SetDisplayPosition(0, 0);
  const auto size = text_rect(balloon_);
  if (!size)
  {
    return;
  }
  const double bw = size->x1 - size->x0;
  const double bh = size->y1 - size->y0;
  const std::vector<ScreenRect> panels = panel_rects();
  auto clamp_rect = [&](double x, double y) {
    x = std::clamp(x, 4.0, std::max(4.0, w - bw - 4));
    y = std::clamp(y, 4.0, std::max(4.0, h - bh - 4));
    return ScreenRect{x, y, x + bw, y + bh};
  };
  auto hits = [&](const ScreenRect& r) {
    return std::count_if(panels.begin(), panels.end(), [&](const ScreenRect& p) { return p.overlaps(r); });
  };
  auto labels_hit = [&](const ScreenRect& r) {
    return std::count_if(drawn_labels_.begin(), drawn_labels_.end(), [&](const DrawnLabel& l) { return l.rect.overlaps(r); });
  };
  // Beside the target, on the side that covers no panel and the fewest labels.
  constexpr double gap = 18;
  const double x = (*d)[0];
  const double y = (*d)[1];
  const ScreenRect candidates[] = {clamp_rect(x + gap, y + gap), clamp_rect(x - gap - bw, y + gap),
    clamp_rect(x + gap, y - gap - bh), clamp_rect(x - gap - bw, y - gap - bh)};
  ScreenRect best = candidates[0];
  auto best_cost = std::numeric_limits<std::ptrdiff_t>::max();
  for (const ScreenRect& r : candidates)
  {
    const std::ptrdiff_t cost = hits(r) * 1000 + labels_hit(r);
    if (cost < best_cost)
    {
      best = r;
      best_cost = cost;
    }
  }
  // Still over a panel (a small window): just above or beside it.
  for (int round = 0; round < 4 && hits(best) > 0; ++round)
  {
    for (const ScreenRect& p : panels)
    {
      if (!p.overlaps(best))
      {
        continue;
      }
      const ScreenRect above = clamp_rect(best.x0, p.y1 + 4);
      const ScreenRect right = clamp_rect(p.x1 + 4, best.y0);
      const ScreenRect below = clamp_rect(best.x0, p.y0 - 4 - bh);
      for (const ScreenRect& r : {above, right, below})
      {
        if (!r.overlaps(p))
        {
          best = r;
          break;
        }
      }
    }
  }
  balloon_->SetDisplayPosition(static_cast<int>(std::lround(best.x0)), static_cast<int>(std::lround(best.y0)));
  balloon_rect_ = best;
}

void SceneView::update_labels(double w, double h)
{
  std::vector<std::size_t> order(label_sources_.size());
  for (std::size_t i = 0; i < order.size(); ++i)
  {
    order[i] = i;
  }
  std::stable_sort(order.begin(), order.end(),
    [this](std::size_t a, std::size_t b) { return label_sources_[a].priority > label_sources_[b].priority; });
  std::vector<ScreenRect> taken = panel_rects();
  if (balloon_rect_)
  {
    taken.push_back(*balloon_rect_);
  }
  const Vector3 right = camera_right();
  const Vector3 up = camera_up();
  constexpr double dx = kTargetRadiusPx + 3; // clear of the glyph
  constexpr double dy = 2;
  vtkNew<vtkPoints> points;
  vtkNew<vtkStringArray> texts;
  texts->SetName("label");
  vtkNew<vtkIntArray> priorities;
  priorities->SetName("priority");
  std::vector<DrawnLabel> drawn;
  for (const std::size_t k : order)
  {
    const LabelSource& l = label_sources_[k];
    if (l.target && balloon_rect_ && balloon_target_ == l.target)
    {
      continue; // the balloon names its target
    }
    const auto d = display_of(l.at);
    if (!d)
    {
      continue;
    }
    // Right of and above the glyph; else left of it, or below: the first place that is free.
    const double x = (*d)[0];
    const double y = (*d)[1];
    const ScreenRect places[] = {{x + dx, y + dy, x + dx + l.w, y + dy + l.h},
      {x - dx - l.w, y + dy, x - dx, y + dy + l.h}, {x + dx, y - dy - l.h, x + dx + l.w, y - dy},
      {x - dx - l.w, y - dy - l.h, x - dx, y - dy}};
    const ScreenRect* free = nullptr;
    for (const ScreenRect& r : places)
    {
      if (r.x0 >= 0 && r.x1 <= w && r.y0 >= 0 && r.y1 <= h &&
          std::none_of(taken.begin(), taken.end(), [&](const ScreenRect& t) { return t.overlaps(r); }))
      {
        free = &r;
        break;
      }
    }
    if (free == nullptr)
    {
      continue;
    }
    const ScreenRect& r = *free;
    taken.push_back(r);
    drawn.push_back({l.text, r});
    // The placer draws the text from its lower left corner at the anchor.
    const double m = metres_per_pixel(l.at);
    const Vector3 at = l.at + (right * (r.x0 - x) + up * (r.y0 - y)) * m;
    points->InsertNextPoint(at.x(), at.y(), at.z());
    texts->InsertNextValue(l.text);
    priorities->InsertNextValue(l.priority);
  }
  drawn_labels_ = std::move(drawn);
  label_poly_->SetPoints(points);
  label_poly_->GetPointData()->AddArray(texts);
  label_poly_->GetPointData()->AddArray(priorities);
  label_poly_->Modified();
}

void SceneView::update_grid_labels(double w, double h)
{
  // A label is drawn where its point on the ground is in front of the camera and on the screen:
  // a point behind the camera would project into the sky. Labels that would overlap a kept one
  // (seen edge-on they crowd) are left out.
  vtkCamera* camera = renderer_->GetActiveCamera();
  const double* e = camera->GetPosition();
  const double* v = camera->GetDirectionOfProjection();
  const Vector3 eye(e[0], e[1], e[2]);
  const Vector3 dop = Vector3(v[0], v[1], v[2]).normalized();
  double range[2];
  camera->GetClippingRange(range);
  vtkNew<vtkPoints> points;
  vtkNew<vtkStringArray> texts;
  texts->SetName("text");
  std::vector<DrawnLabel> drawn;
  // Clear of the panels, the legend, the balloon, the scale bar and the north arrow too.
  std::vector<ScreenRect> taken = panel_rects();
  for (const auto& r : {balloon_rect_, scale_rect_, north_rect_})
  {
    if (r)
    {
      taken.push_back(*r);
    }
  }
  for (std::size_t k = 0; k < grid_label_at_.size(); ++k)
  {
    const Vector3& p = grid_label_at_[k];
    if ((p - eye).dot(dop) <= std::max(range[0], 1e-6))
    {
      continue;
    }
    const auto d = display_of(p);
    if (!d || (*d)[0] < 0 || (*d)[0] > w || (*d)[1] < 0 || (*d)[1] > h)
    {
      continue;
    }
    // Centred under the point (font 12): about 7 px a character, 14 px high.
    const double half = 3.5 * static_cast<double>(grid_label_text_[k].size()) + 2;
    const ScreenRect r{(*d)[0] - half, (*d)[1] - 15, (*d)[0] + half, (*d)[1]};
    if (std::any_of(drawn.begin(), drawn.end(), [&](const DrawnLabel& o) { return o.rect.overlaps(r); }) ||
        std::any_of(taken.begin(), taken.end(), [&](const ScreenRect& t) { return t.overlaps(r); }))
    {
      continue;
    }
    drawn.push_back({grid_label_text_[k], r});
    points->InsertNextPoint(p.x(), p.y(), p.z());
    texts->InsertNextValue(grid_label_text_[k]);
  }
  drawn_grid_labels_ = std::move(drawn);
  grid_label_poly_->SetPoints(points);
  grid_label_poly_->GetPointData()->AddArray(texts);
  grid_label_poly_->Modified();
}

} // namespace tnav::viz::detail
