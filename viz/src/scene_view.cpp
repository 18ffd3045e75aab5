#include "scene_view.hpp"

#include <tnav/core/error.hpp>

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkAxesActor.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCaptionActor2D.h>
#include <vtkCellArray.h>
#include <vtkConeSource.h>
#include <vtkCoordinate.h>
#include <vtkCubeSource.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkGlyph3DMapper.h>
#include <vtkIntArray.h>
#include <vtkLabelPlacementMapper.h>
#include <vtkLabeledDataMapper.h>
#include <vtkLegendBoxActor.h>
#include <vtkLookupTable.h>
#include <vtkMatrix4x4.h>
#include <vtkPointData.h>
#include <vtkPointSetToLabelHierarchy.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRegularPolygonSource.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>
#include <vtkStringArray.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <Eigen/Eigenvalues>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace tnav::viz
{

Geodetic SceneData::frame_origin() const
{
  if (origin)
  {
    return *origin;
  }
  if (!observers.empty())
  {
    return observers.front().position;
  }
  if (!targets.empty())
  {
    return targets.front().position;
  }
  if (!references.empty())
  {
    return references.front().position;
  }
  return {};
}

ViewPreset parse_view_preset(std::string_view text, std::string_view field)
{
  for (const ViewPreset v : {ViewPreset::top, ViewPreset::iso, ViewPreset::side, ViewPreset::observer})
  {
    if (text == to_string(v))
    {
      return v;
    }
  }
  throw ParseError(fmt::format("{}: '{}' is not a view (expected top, iso, side or observer)", field, text));
}

std::string_view to_string(ViewPreset view)
{
  switch (view)
  {
  case ViewPreset::top:
    return "top";
  case ViewPreset::iso:
    return "iso";
  case ViewPreset::side:
    return "side";
  case ViewPreset::observer:
    return "observer";
  }
  return "iso";
}

namespace detail
{
namespace
{

// sqrt of the 90 % quantile of chi-square with 3 degrees of freedom (6.25139).
constexpr double kP90Scale3d = 2.50028;

void set_colour(vtkProperty* p, Colour c)
{
  p->SetColor(c.r, c.g, c.b);
}

void set_colour(vtkTextProperty* p, Colour c)
{
  p->SetColor(c.r, c.g, c.b);
}

std::array<unsigned char, 3> bytes(Colour c)
{
  auto b = [](double v) { return static_cast<unsigned char>(std::lround(std::clamp(v, 0.0, 1.0) * 255)); };
  return {b(c.r), b(c.g), b(c.b)};
}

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

vtkSmartPointer<vtkActor> make_actor(vtkPolyData* poly)
{
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  return actor;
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

double nice_floor(double x)
{
  if (!(x > 0) || !std::isfinite(x))
  {
    return 1;
  }
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  const double m = x / p;
  return (m >= 5 ? 5 : m >= 2 ? 2 : 1) * p;
}

std::string format_distance(double metres)
{
  if (metres == 0)
  {
    return "0 m";
  }
  if (metres >= 1000)
  {
    return fmt::format("{:g} km", metres / 1000);
  }
  if (metres >= 1)
  {
    return fmt::format("{:g} m", metres);
  }
  return fmt::format("{:g} cm", metres * 100);
}

SceneView::SceneView(SceneData data, SceneOptions options, ImageSize size)
  : data_(std::move(data))
  , options_(options)
  , size_(size)
  , frame_(data_.frame_origin())
{
  renderer_->GradientBackgroundOn();
  renderer_->SetBackground(palette::background_bottom.r, palette::background_bottom.g, palette::background_bottom.b);
  renderer_->SetBackground2(palette::background_top.r, palette::background_top.g, palette::background_top.b);
  renderer_->UseFXAAOff();

  build_frame_and_extent();
  build_grid();
  build_axes();
  build_observers();
  build_references();
  build_tracks();
  build_targets();
  build_overlays();
  build_legend();
  set_options(options_);
  apply_view(options_.view);

  on_start_ = vtkSmartPointer<vtkCallbackCommand>::New();
  on_start_->SetClientData(this);
  on_start_->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
    static_cast<SceneView*>(self)->update_screen_overlays();
  });
  renderer_->AddObserver(vtkCommand::StartEvent, on_start_);
}

SceneView::~SceneView()
{
  renderer_->RemoveObserver(on_start_);
}

void SceneView::build_frame_and_extent()
{
  for (const ObserverStation& s : data_.observers)
  {
    station_enu_.push_back(frame_.enu(s.position));
  }
  for (const ScenePoint& r : data_.references)
  {
    reference_enu_.push_back(frame_.enu(r.position));
  }
  target_enu_.resize(data_.targets.size());
  target_raw_.assign(data_.targets.size(), false);
  selected_.assign(data_.targets.size(), false);

  constexpr double inf = std::numeric_limits<double>::infinity();
  std::array<double, 6> b{inf, -inf, inf, -inf, inf, -inf};
  auto grow = [&b](const Vector3& p) {
    for (int k = 0; k < 3; ++k)
    {
      b[2 * k] = std::min(b[2 * k], p[k]);
      b[2 * k + 1] = std::max(b[2 * k + 1], p[k]);
    }
  };
  for (const Vector3& p : station_enu_)
  {
    grow(p);
  }
  for (const Vector3& p : reference_enu_)
  {
    grow(p);
  }
  for (const SceneTarget& t : data_.targets)
  {
    grow(frame_.enu(t.position));
    if (t.raw_position)
    {
      grow(frame_.enu(*t.raw_position));
    }
  }
  for (const SceneTrack& track : data_.tracks)
  {
    for (const TrackPoint& p : track.points)
    {
      grow(frame_.enu(p.position));
    }
  }
  if (!(b[0] <= b[1]))
  {
    b = {-50, 50, -50, 50, 0, 0}; // an empty session: a 100 m square around the origin
  }
  // At least 20 m across, so one target alone still gets a grid and a scale.
  for (int k = 0; k < 2; ++k)
  {
    const double centre = 0.5 * (b[2 * k] + b[2 * k + 1]);
    const double half = std::max(10.0, 0.5 * (b[2 * k + 1] - b[2 * k]));
    b[2 * k] = centre - half;
    b[2 * k + 1] = centre + half;
  }
  bounds_ = b;
  const double across = std::max(b[1] - b[0], b[3] - b[2]);
  marker_ = std::max(0.05, across * 0.005);
  grid_spacing_ = nice_floor(across / 6);
  ground_ = std::min(0.0, b[4]);
}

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
  vtkNew<vtkPolyData> label_poly;
  label_poly->SetPoints(label_points);
  label_poly->GetPointData()->AddArray(text);
  vtkNew<vtkLabeledDataMapper> mapper;
  mapper->SetInputData(label_poly);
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

void SceneView::build_observers()
{
  if (station_enu_.empty())
  {
    return;
  }
  vtkNew<vtkPoints> points;
  vtkNew<vtkDoubleArray> direction;
  direction->SetName("direction");
  direction->SetNumberOfComponents(3);
  for (std::size_t i = 0; i < station_enu_.size(); ++i)
  {
    const Vector3& p = station_enu_[i];
    points->InsertNextPoint(p.x(), p.y(), p.z());
    const double h = data_.observers[i].heading * std::numbers::pi / 180;
    direction->InsertNextTuple3(std::sin(h), std::cos(h), 0);
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->GetPointData()->AddArray(direction);
  vtkNew<vtkConeSource> cone;
  cone->SetHeight(marker_ * 6);
  cone->SetRadius(marker_ * 2.2);
  cone->SetResolution(24);
  cone->SetCenter(marker_ * 1.5, 0, 0); // the apex ahead of the station, the base around it
  vtkNew<vtkGlyph3DMapper> mapper;
  mapper->SetInputData(poly);
  mapper->SetSourceConnection(cone->GetOutputPort());
  mapper->SetOrientationArray("direction");
  mapper->SetOrientationModeToDirection();
  mapper->ScalingOff();
  mapper->ScalarVisibilityOff();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  set_colour(actor->GetProperty(), palette::observer);
  actor->PickableOff();
  renderer_->AddActor(actor);

  if (station_enu_.size() > 1)
  {
    vtkNew<vtkPolyData> path;
    path->SetPoints(points);
    vtkNew<vtkCellArray> line;
    line->InsertNextCell(static_cast<int>(station_enu_.size()));
    for (std::size_t i = 0; i < station_enu_.size(); ++i)
    {
      line->InsertCellPoint(static_cast<vtkIdType>(i));
    }
    path->SetLines(line);
    auto path_actor = make_actor(path);
    set_colour(path_actor->GetProperty(), palette::observer);
    path_actor->GetProperty()->SetLineWidth(2);
    path_actor->GetProperty()->SetOpacity(0.6);
    path_actor->PickableOff();
    renderer_->AddActor(path_actor);
  }
}

void SceneView::build_references()
{
  if (reference_enu_.empty())
  {
    return;
  }
  vtkNew<vtkPoints> points;
  for (const Vector3& p : reference_enu_)
  {
    points->InsertNextPoint(p.x(), p.y(), p.z());
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  vtkNew<vtkCubeSource> cube;
  cube->SetXLength(marker_ * 2.6);
  cube->SetYLength(marker_ * 2.6);
  cube->SetZLength(marker_ * 2.6);
  vtkNew<vtkGlyph3DMapper> mapper;
  mapper->SetInputData(poly);
  mapper->SetSourceConnection(cube->GetOutputPort());
  mapper->ScalingOff();
  mapper->ScalarVisibilityOff();
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  set_colour(actor->GetProperty(), palette::reference);
  actor->PickableOff();
  renderer_->AddActor(actor);
}

void SceneView::build_tracks()
{
  if (data_.tracks.empty())
  {
    return;
  }
  track_t0_ = std::numeric_limits<double>::infinity();
  track_t1_ = -track_t0_;
  for (const SceneTrack& track : data_.tracks)
  {
    std::vector<std::pair<double, Vector3>> fixes;
    for (const TrackPoint& p : track.points)
    {
      track_t0_ = std::min(track_t0_, p.time);
      track_t1_ = std::max(track_t1_, p.time);
      fixes.emplace_back(p.time, frame_.enu(p.position));
      track_times_.push_back(p.time);
    }
    track_enu_.push_back(std::move(fixes));
  }
  std::sort(track_times_.begin(), track_times_.end());
  track_times_.erase(std::unique(track_times_.begin(), track_times_.end()), track_times_.end());

  track_poly_ = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkLookupTable> lut; // early = violet, late = yellow (a short viridis)
  lut->SetNumberOfTableValues(5);
  lut->SetTableValue(0, 0.267, 0.005, 0.329);
  lut->SetTableValue(1, 0.231, 0.322, 0.545);
  lut->SetTableValue(2, 0.129, 0.569, 0.549);
  lut->SetTableValue(3, 0.369, 0.788, 0.384);
  lut->SetTableValue(4, 0.993, 0.906, 0.144);
  lut->SetTableRange(0, 1);
  lut->Build();
  auto actor = make_actor(track_poly_);
  auto* mapper = vtkPolyDataMapper::SafeDownCast(actor->GetMapper());
  mapper->SetLookupTable(lut);
  mapper->SetScalarRange(0, 1);
  mapper->InterpolateScalarsBeforeMappingOn();
  actor->GetProperty()->SetLineWidth(3);
  actor->GetProperty()->LightingOff();
  actor->PickableOff();
  renderer_->AddActor(actor);

  // Where each moving target is at the playback time (white spheres), hidden until played.
  track_cursor_poly_ = vtkSmartPointer<vtkPolyData>::New();
  track_cursor_poly_->SetPoints(vtkNew<vtkPoints>());
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(marker_ * 1.6);
  sphere->SetThetaResolution(20);
  sphere->SetPhiResolution(14);
  vtkNew<vtkGlyph3DMapper> cursor_mapper;
  cursor_mapper->SetInputData(track_cursor_poly_);
  cursor_mapper->SetSourceConnection(sphere->GetOutputPort());
  cursor_mapper->ScalingOff();
  cursor_mapper->ScalarVisibilityOff();
  track_cursor_actor_ = vtkSmartPointer<vtkActor>::New();
  track_cursor_actor_->SetMapper(cursor_mapper);
  track_cursor_actor_->GetProperty()->SetColor(1, 1, 1);
  track_cursor_actor_->PickableOff();
  track_cursor_actor_->VisibilityOff();
  renderer_->AddActor(track_cursor_actor_);
  set_track_time(std::nullopt);
}

void SceneView::set_track_time(std::optional<double> time)
{
  if (!track_poly_)
  {
    return;
  }
  track_time_ = time;
  const double span = track_t1_ > track_t0_ ? track_t1_ - track_t0_ : 1.0;
  vtkNew<vtkPoints> points;
  vtkNew<vtkFloatArray> scalars;
  scalars->SetName("time");
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkPoints> cursor;
  for (const auto& fixes : track_enu_)
  {
    std::vector<vtkIdType> ids;
    std::optional<Vector3> at;
    for (std::size_t k = 0; k < fixes.size(); ++k)
    {
      const auto& [t, p] = fixes[k];
      if (time && t > *time)
      {
        if (k > 0)
        {
          const auto& [ta, pa] = fixes[k - 1];
          const double f = t > ta ? (*time - ta) / (t - ta) : 0.0;
          at = pa + f * (p - pa);
          ids.push_back(points->InsertNextPoint(at->x(), at->y(), at->z()));
          scalars->InsertNextValue(static_cast<float>((*time - track_t0_) / span));
        }
        break;
      }
      ids.push_back(points->InsertNextPoint(p.x(), p.y(), p.z()));
      scalars->InsertNextValue(static_cast<float>((t - track_t0_) / span));
      at = p;
    }
    if (ids.size() >= 2)
    {
      lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    }
    if (time && at && *time >= fixes.front().first)
    {
      cursor->InsertNextPoint(at->x(), at->y(), at->z());
    }
  }
  track_poly_->SetPoints(points);
  track_poly_->SetLines(lines);
  track_poly_->GetPointData()->SetScalars(scalars);
  track_poly_->Modified();
  track_cursor_poly_->SetPoints(cursor);
  track_cursor_poly_->Modified();
  track_cursor_actor_->SetVisibility(time.has_value());
}

void SceneView::build_targets()
{
  glyphs_ = data_.targets.size() <= kGlyphTargetLimit;

  targets_poly_ = vtkSmartPointer<vtkPolyData>::New();
  targets_poly_->SetPoints(vtkNew<vtkPoints>());
  vtkNew<vtkUnsignedCharArray> colours;
  colours->SetName("colour");
  colours->SetNumberOfComponents(3);
  targets_poly_->GetPointData()->SetScalars(colours);
  targets_actor_ = vtkSmartPointer<vtkActor>::New();
  if (glyphs_)
  {
    vtkNew<vtkSphereSource> sphere;
    sphere->SetRadius(marker_);
    sphere->SetThetaResolution(20);
    sphere->SetPhiResolution(14);
    vtkNew<vtkGlyph3DMapper> mapper;
    mapper->SetInputData(targets_poly_);
    mapper->SetSourceConnection(sphere->GetOutputPort());
    mapper->ScalingOff();
    mapper->SetColorModeToDirectScalars();
    mapper->SetScalarModeToUsePointData();
    targets_actor_->SetMapper(mapper);
  }
  else
  {
    targets_poly_->SetVerts(vtkNew<vtkCellArray>());
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputData(targets_poly_);
    mapper->SetColorModeToDirectScalars();
    mapper->SetScalarModeToUsePointData();
    targets_actor_->SetMapper(mapper);
    targets_actor_->GetProperty()->SetPointSize(3);
    targets_actor_->GetProperty()->LightingOff();
  }
  renderer_->AddActor(targets_actor_);

  // The selection halo: larger translucent spheres around the selected targets.
  halo_poly_ = vtkSmartPointer<vtkPolyData>::New();
  halo_poly_->SetPoints(vtkNew<vtkPoints>());
  {
    vtkNew<vtkSphereSource> sphere;
    sphere->SetRadius(marker_ * 3.2);
    sphere->SetThetaResolution(24);
    sphere->SetPhiResolution(16);
    vtkNew<vtkGlyph3DMapper> mapper;
    mapper->SetInputData(halo_poly_);
    mapper->SetSourceConnection(sphere->GetOutputPort());
    mapper->ScalingOff();
    mapper->ScalarVisibilityOff();
    halo_actor_ = vtkSmartPointer<vtkActor>::New();
    halo_actor_->SetMapper(mapper);
    set_colour(halo_actor_->GetProperty(), palette::selected);
    halo_actor_->GetProperty()->SetOpacity(0.35);
    halo_actor_->PickableOff();
    renderer_->AddActor(halo_actor_);
  }

  sight_poly_ = vtkSmartPointer<vtkPolyData>::New();
  sight_actor_ = make_actor(sight_poly_);
  set_colour(sight_actor_->GetProperty(), palette::sight);
  sight_actor_->GetProperty()->SetOpacity(0.45);
  sight_actor_->GetProperty()->LightingOff();
  sight_actor_->PickableOff();
  renderer_->AddActor(sight_actor_);

  ellipsoid_poly_ = vtkSmartPointer<vtkPolyData>::New();
  ellipsoid_actor_ = make_actor(ellipsoid_poly_);
  auto* emapper = vtkPolyDataMapper::SafeDownCast(ellipsoid_actor_->GetMapper());
  emapper->SetColorModeToDirectScalars();
  emapper->SetScalarModeToUsePointData();
  ellipsoid_actor_->GetProperty()->SetOpacity(0.35);
  ellipsoid_actor_->GetProperty()->BackfaceCullingOn();
  ellipsoid_actor_->PickableOff();
  renderer_->AddActor(ellipsoid_actor_);

  measure_poly_ = vtkSmartPointer<vtkPolyData>::New();
  measure_actor_ = make_actor(measure_poly_);
  measure_actor_->GetProperty()->SetColor(1, 1, 1);
  measure_actor_->GetProperty()->SetLineWidth(3);
  measure_actor_->GetProperty()->LightingOff();
  measure_actor_->PickableOff();
  measure_actor_->VisibilityOff();
  renderer_->AddActor(measure_actor_);

  // Labels of targets and reference points, decluttered: a label that would overlap one of higher
  // priority is not drawn (selected > reference > target).
  label_poly_ = vtkSmartPointer<vtkPolyData>::New();
  vtkNew<vtkPointSetToLabelHierarchy> hierarchy;
  hierarchy->SetInputData(label_poly_);
  hierarchy->SetLabelArrayName("label");
  hierarchy->SetPriorityArrayName("priority");
  vtkNew<vtkTextProperty> text;
  text->SetFontSize(14);
  set_colour(text, palette::text);
  text->SetBold(0);
  text->SetShadow(0);
  text->SetJustificationToLeft();
  text->SetVerticalJustificationToBottom();
  hierarchy->SetTextProperty(text);
  vtkNew<vtkLabelPlacementMapper> placer;
  placer->SetInputConnection(hierarchy->GetOutputPort());
  placer->SetShapeToRoundedRect();
  placer->SetStyleToFilled();
  placer->SetBackgroundColor(0.03, 0.04, 0.06);
  placer->SetBackgroundOpacity(0.6);
  placer->SetMargin(3);
  placer->PlaceAllLabelsOff(); // declutter: a label overlapping one of higher priority is left out
  label_actor_ = vtkSmartPointer<vtkActor2D>::New();
  label_actor_->SetMapper(placer);
  label_actor_->PickableOff();
  renderer_->AddActor2D(label_actor_);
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
  if (!data_.observers.empty())
  {
    entries.push_back({polygon_symbol(3, true), "observer (heading)", palette::observer});
  }
  if (!data_.references.empty())
  {
    entries.push_back({polygon_symbol(4, true), "reference point", palette::reference});
  }
  entries.push_back({polygon_symbol(24, true), "target, raw", palette::raw});
  if (any_calibrated)
  {
    entries.push_back({polygon_symbol(24, true), "target, calibrated", palette::calibrated});
  }
  entries.push_back({polygon_symbol(24, true), "target, selected", palette::selected});
  if (!data_.targets.empty() && !data_.observers.empty())
  {
    entries.push_back({line_symbol(), "line of sight", palette::sight});
  }
  if (any_covariance)
  {
    entries.push_back({polygon_symbol(24, false),
      options_.ellipsoid_scale == EllipsoidScale::p90 ? "error ellipsoid, 90 %" : "error ellipsoid, 1 sigma",
      palette::raw});
  }
  if (!data_.tracks.empty())
  {
    entries.push_back({line_symbol(), "track (violet early, yellow late)", Colour{0.129, 0.569, 0.549}});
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

Colour SceneView::target_colour(std::size_t i) const
{
  if (selected_[i] || data_.targets[i].state == TargetState::selected)
  {
    return palette::selected;
  }
  if (data_.targets[i].state == TargetState::calibrated && !target_raw_[i])
  {
    return palette::calibrated;
  }
  return palette::raw;
}

bool SceneView::shown_raw(std::size_t i) const
{
  return target_raw_.at(i);
}

Geodetic SceneView::shown_geodetic(std::size_t i) const
{
  const SceneTarget& t = data_.targets.at(i);
  return target_raw_[i] && t.raw_position ? *t.raw_position : t.position;
}

void SceneView::set_options(const SceneOptions& options)
{
  options_ = options;
  grid_actor_->SetVisibility(options_.grid);
  grid_labels_->SetVisibility(options_.grid);
  label_actor_->SetVisibility(options_.labels);
  sight_actor_->SetVisibility(options_.lines_of_sight);
  ellipsoid_actor_->SetVisibility(options_.ellipsoids);
  legend_->SetVisibility(options_.legend);
  info_->SetVisibility(options_.info);
  refresh_targets();
}

void SceneView::set_selection(const std::vector<std::size_t>& targets)
{
  selected_.assign(data_.targets.size(), false);
  selection_.clear();
  for (const std::size_t i : targets)
  {
    if (i < data_.targets.size())
    {
      selected_[i] = true;
      selection_.push_back(i);
    }
  }
  refresh_targets();
}

void SceneView::set_balloon(std::optional<std::size_t> target, const std::string& text)
{
  balloon_target_ = target;
  balloon_->SetInput(text.c_str());
  balloon_->SetVisibility(target.has_value() && target < data_.targets.size());
}

void SceneView::set_measurement_line(std::optional<std::array<std::size_t, 2>> targets)
{
  if (!targets || (*targets)[0] >= data_.targets.size() || (*targets)[1] >= data_.targets.size())
  {
    measure_actor_->VisibilityOff();
    return;
  }
  vtkNew<vtkPoints> points;
  for (const std::size_t i : *targets)
  {
    const Vector3& p = target_enu_[i];
    points->InsertNextPoint(p.x(), p.y(), p.z());
  }
  vtkNew<vtkCellArray> line;
  const vtkIdType ids[2] = {0, 1};
  line->InsertNextCell(2, ids);
  measure_poly_->SetPoints(points);
  measure_poly_->SetLines(line);
  measure_poly_->Modified();
  measure_actor_->VisibilityOn();
}

void SceneView::refresh_targets()
{
  const std::size_t n = data_.targets.size();
  for (std::size_t i = 0; i < n; ++i)
  {
    const SceneTarget& t = data_.targets[i];
    target_raw_[i] = options_.raw && t.raw_position.has_value();
    target_enu_[i] = frame_.enu(target_raw_[i] ? *t.raw_position : t.position);
  }

  // Points and colours.
  vtkNew<vtkPoints> points;
  points->SetNumberOfPoints(static_cast<vtkIdType>(n));
  vtkNew<vtkUnsignedCharArray> colours;
  colours->SetName("colour");
  colours->SetNumberOfComponents(3);
  colours->SetNumberOfTuples(static_cast<vtkIdType>(n));
  for (std::size_t i = 0; i < n; ++i)
  {
    const Vector3& p = target_enu_[i];
    points->SetPoint(static_cast<vtkIdType>(i), p.x(), p.y(), p.z());
    const auto c = bytes(target_colour(i));
    colours->SetTypedTuple(static_cast<vtkIdType>(i), c.data());
  }
  targets_poly_->SetPoints(points);
  targets_poly_->GetPointData()->SetScalars(colours);
  if (!glyphs_)
  {
    vtkNew<vtkCellArray> verts;
    verts->AllocateExact(static_cast<vtkIdType>(n), static_cast<vtkIdType>(n));
    for (vtkIdType i = 0; i < static_cast<vtkIdType>(n); ++i)
    {
      verts->InsertNextCell(1, &i);
    }
    targets_poly_->SetVerts(verts);
  }
  targets_poly_->Modified();

  vtkNew<vtkPoints> halo;
  for (const std::size_t i : selection_)
  {
    halo->InsertNextPoint(target_enu_[i].x(), target_enu_[i].y(), target_enu_[i].z());
  }
  halo_poly_->SetPoints(halo);
  halo_poly_->Modified();

  // Lines of sight from each target's station.
  {
    vtkNew<vtkPoints> lp;
    vtkNew<vtkCellArray> lines;
    for (std::size_t i = 0; i < n; ++i)
    {
      const std::size_t s = data_.targets[i].station;
      if (s >= station_enu_.size() || (!glyphs_ && !selected_[i]))
      {
        continue; // above the glyph limit only the selected targets' lines: 1e5 long translucent
                  // lines cost seconds a frame in software rendering
      }
      const vtkIdType a = lp->InsertNextPoint(station_enu_[s].x(), station_enu_[s].y(), station_enu_[s].z());
      const vtkIdType b = lp->InsertNextPoint(target_enu_[i].x(), target_enu_[i].y(), target_enu_[i].z());
      const vtkIdType ids[2] = {a, b};
      lines->InsertNextCell(2, ids);
    }
    sight_poly_->SetPoints(lp);
    sight_poly_->SetLines(lines);
    sight_poly_->Modified();
  }

  // Ellipsoids: a unit sphere mapped through V diag(k sqrt(lambda)) for every target with a
  // covariance (only the selected ones above the glyph limit), all in one polydata.
  {
    vtkNew<vtkSphereSource> unit;
    unit->SetRadius(1);
    unit->SetThetaResolution(24);
    unit->SetPhiResolution(16);
    unit->Update();
    vtkPolyData* sphere = unit->GetOutput();
    const vtkIdType np = sphere->GetNumberOfPoints();
    const double k = options_.ellipsoid_scale == EllipsoidScale::p90 ? kP90Scale3d : 1.0;
    vtkNew<vtkPoints> ep;
    vtkNew<vtkFloatArray> normals;
    normals->SetNumberOfComponents(3);
    vtkNew<vtkUnsignedCharArray> ecol;
    ecol->SetNumberOfComponents(3);
    vtkNew<vtkCellArray> polys;
    for (std::size_t i = 0; i < n; ++i)
    {
      const auto& cov = data_.targets[i].covariance_enu;
      if (!cov || !cov->allFinite() || (!glyphs_ && !selected_[i]))
      {
        continue;
      }
      const Eigen::SelfAdjointEigenSolver<Matrix3> eig(*cov);
      const Vector3 axes = (eig.eigenvalues().cwiseMax(0.0).cwiseSqrt() * k).cwiseMax(1e-4);
      // A proper rotation: with a reflection the sphere's triangles turn inside out (black, culled).
      Matrix3 rotation = eig.eigenvectors();
      if (rotation.determinant() < 0)
      {
        rotation.col(0) *= -1;
      }
      const Matrix3 to_world = rotation * axes.asDiagonal();
      const Matrix3 normal_map = rotation * axes.cwiseInverse().asDiagonal();
      const vtkIdType base = ep->GetNumberOfPoints();
      const auto c = bytes(target_colour(i));
      for (vtkIdType j = 0; j < np; ++j)
      {
        double u[3];
        sphere->GetPoint(j, u);
        const Vector3 uv(u[0], u[1], u[2]);
        const Vector3 p = target_enu_[i] + to_world * uv;
        ep->InsertNextPoint(p.x(), p.y(), p.z());
        const Vector3 nrm = (normal_map * uv).normalized();
        normals->InsertNextTuple3(nrm.x(), nrm.y(), nrm.z());
        ecol->InsertNextTypedTuple(c.data());
      }
      vtkCellArray* cells = sphere->GetPolys();
      const vtkIdType* ids = nullptr;
      vtkIdType count = 0;
      for (cells->InitTraversal(); cells->GetNextCell(count, ids) != 0;)
      {
        polys->InsertNextCell(count);
        for (vtkIdType m = 0; m < count; ++m)
        {
          polys->InsertCellPoint(base + ids[m]);
        }
      }
    }
    ellipsoid_poly_->SetPoints(ep);
    ellipsoid_poly_->SetPolys(polys);
    ellipsoid_poly_->GetPointData()->SetNormals(normals);
    ellipsoid_poly_->GetPointData()->SetScalars(ecol);
    ellipsoid_poly_->Modified();
  }

  // Labels: every target up to the label limit, the selected ones above it, the reference points.
  {
    vtkNew<vtkPoints> lp;
    vtkNew<vtkStringArray> label;
    label->SetName("label");
    vtkNew<vtkIntArray> priority;
    priority->SetName("priority");
    const double offset = marker_ * 1.3;
    auto add = [&](const Vector3& p, const std::string& text, int rank) {
      lp->InsertNextPoint(p.x() + offset, p.y(), p.z() + offset);
      label->InsertNextValue(text);
      priority->InsertNextValue(rank);
    };
    for (std::size_t i = 0; i < reference_enu_.size(); ++i)
    {
      add(reference_enu_[i], data_.references[i].name, 5);
    }
    for (std::size_t i = 0; i < n; ++i)
    {
      if (n <= kLabelTargetLimit || selected_[i])
      {
        add(target_enu_[i], data_.targets[i].name, selected_[i] ? 10 : 1);
      }
    }
    label_poly_->SetPoints(lp);
    label_poly_->GetPointData()->AddArray(label);
    label_poly_->GetPointData()->AddArray(priority);
    label_poly_->Modified();
  }
  refresh_info();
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
  counts += fmt::format(", {} reference point{}, {} station{}", data_.references.size(),
    data_.references.size() == 1 ? "" : "s", data_.observers.size(), data_.observers.size() == 1 ? "" : "s");
  if (!data_.tracks.empty())
  {
    counts += fmt::format(", {} track{}", data_.tracks.size(), data_.tracks.size() == 1 ? "" : "s");
  }
  return fmt::format("session  {}\n{}\ncalibration  {}{}\nENU origin  {:.7f}°{} {:.7f}°{} h {:.2f} m\ngrid {}   "
                     "view {}{}",
    data_.session.empty() ? "(unnamed)" : data_.session, counts, data_.calibration,
    options_.raw ? " (showing raw positions)" : "", std::abs(o.lat), o.lat < 0 ? "S" : "N", std::abs(o.lon),
    o.lon < 0 ? "W" : "E", o.h, format_distance(grid_spacing_), to_string(options_.view),
    data_.targets.size() > kGlyphTargetLimit ? "   (targets as points)"
    : data_.targets.size() > kLabelTargetLimit ? "   (labels: selected targets)"
                                               : "");
}

void SceneView::refresh_info()
{
  info_->SetInput(info_text().c_str());
}

void SceneView::apply_view(ViewPreset view)
{
  vtkCamera* camera = renderer_->GetActiveCamera();
  camera->SetViewAngle(30);
  const Vector3 centre(
    0.5 * (bounds_[0] + bounds_[1]), 0.5 * (bounds_[2] + bounds_[3]), 0.5 * (bounds_[4] + bounds_[5]));
  double b[6] = {bounds_[0], bounds_[1], bounds_[2], bounds_[3], std::min(bounds_[4], ground_), bounds_[5]};
  if (view == ViewPreset::observer && station_enu_.empty())
  {
    view = ViewPreset::iso; // no observer to look from
  }
  options_.view = view;
  axes_->SetVisibility(view != ViewPreset::observer); // they would stand in the observer's face
  switch (view)
  {
  case ViewPreset::top:
    camera->SetFocalPoint(centre.x(), centre.y(), centre.z());
    camera->SetPosition(centre.x(), centre.y(), centre.z() + 1);
    camera->SetViewUp(0, 1, 0);
    break;
  case ViewPreset::iso:
    camera->SetFocalPoint(centre.x(), centre.y(), centre.z());
    camera->SetPosition(centre.x() - 0.5, centre.y() - 0.75, centre.z() + 0.6);
    camera->SetViewUp(0, 0, 1);
    break;
  case ViewPreset::side:
    camera->SetFocalPoint(centre.x(), centre.y(), centre.z());
    camera->SetPosition(centre.x(), centre.y() - 1, centre.z() + 0.12);
    camera->SetViewUp(0, 0, 1);
    break;
  case ViewPreset::observer:
  {
    // Over the observer's shoulder: a little behind and above the first station, looking along
    // its heading and slightly down, so the ground, the lines of sight and the targets show.
    const double h = data_.observers.front().heading * std::numbers::pi / 180;
    const double across = std::max(bounds_[1] - bounds_[0], bounds_[3] - bounds_[2]);
    const Vector3 ahead(std::sin(h), std::cos(h), 0);
    const Vector3 eye = station_enu_.front() - ahead * (across * 0.08) + Vector3(0, 0, across * 0.06);
    const Vector3 look = station_enu_.front() + ahead * (across * 0.5);
    camera->SetPosition(eye.x(), eye.y(), eye.z());
    camera->SetFocalPoint(look.x(), look.y(), look.z());
    camera->SetViewUp(0, 0, 1);
    camera->SetViewAngle(55);
    renderer_->ResetCameraClippingRange();
    refresh_info();
    return;
  }
  }
  if (view == ViewPreset::top)
  {
    // Fit the horizontal extent exactly: the bounding sphere VTK fits would waste the corners.
    const double aspect = static_cast<double>(size_.width) / std::max(1, size_.height);
    const double half = 1.12 * std::max(0.5 * (b[3] - b[2]), 0.5 * (b[1] - b[0]) / aspect);
    const double distance = half / std::tan(0.5 * camera->GetViewAngle() * std::numbers::pi / 180);
    camera->SetPosition(centre.x(), centre.y(), b[5] + distance);
    camera->SetFocalPoint(centre.x(), centre.y(), b[5]);
  }
  else
  {
    renderer_->ResetCamera(b);
    camera->Zoom(1.15);
  }
  renderer_->ResetCameraClippingRange();
  refresh_info();
}

std::optional<std::array<double, 2>> SceneView::display_of(const Vector3& enu) const
{
  const int* size = renderer_->GetSize();
  const double aspect = size[1] > 0 ? static_cast<double>(size[0]) / size[1] : 1.0;
  vtkMatrix4x4* m = renderer_->GetActiveCamera()->GetCompositeProjectionTransformMatrix(aspect, -1, 1);
  const double in[4] = {enu.x(), enu.y(), enu.z(), 1};
  double out[4];
  m->MultiplyPoint(in, out);
  if (out[3] <= 0)
  {
    return std::nullopt;
  }
  const double* vp = renderer_->GetViewport();
  const int* origin = renderer_->GetOrigin();
  (void)vp;
  return std::array<double, 2>{
    origin[0] + (out[0] / out[3] + 1) * 0.5 * size[0], origin[1] + (out[1] / out[3] + 1) * 0.5 * size[1]};
}

std::optional<std::size_t> SceneView::pick_target(double x, double y, double radius) const
{
  const int* size = renderer_->GetSize();
  const double aspect = size[1] > 0 ? static_cast<double>(size[0]) / size[1] : 1.0;
  vtkMatrix4x4* m = renderer_->GetActiveCamera()->GetCompositeProjectionTransformMatrix(aspect, -1, 1);
  const int* origin = renderer_->GetOrigin();
  std::optional<std::size_t> best;
  double best_d2 = radius * radius;
  double best_depth = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < target_enu_.size(); ++i)
  {
    const double in[4] = {target_enu_[i].x(), target_enu_[i].y(), target_enu_[i].z(), 1};
    double out[4];
    m->MultiplyPoint(in, out);
    if (out[3] <= 0)
    {
      continue;
    }
    const double dx = origin[0] + (out[0] / out[3] + 1) * 0.5 * size[0] - x;
    const double dy = origin[1] + (out[1] / out[3] + 1) * 0.5 * size[1] - y;
    const double d2 = dx * dx + dy * dy;
    const double depth = out[2] / out[3];
    if (d2 < best_d2 - 1e-9 || (d2 <= best_d2 + 1e-9 && best && depth < best_depth))
    {
      best = i;
      best_d2 = d2;
      best_depth = depth;
    }
  }
  return best;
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
    vtkNew<vtkPoints> p;
    vtkNew<vtkCellArray> lines;
    if (a && b)
    {
      const double px_per_m = std::hypot((*b)[0] - (*a)[0], (*b)[1] - (*a)[1]) / grid_spacing_;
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
      }
    }
    scale_poly_->SetPoints(p);
    scale_poly_->SetLines(lines);
    scale_poly_->Modified();
    scale_text_->SetVisibility(scale_bar_metres_ > 0);
  }

  // Balloon next to its target.
  if (balloon_target_ && *balloon_target_ < target_enu_.size())
  {
    const auto d = display_of(target_enu_[*balloon_target_]);
    balloon_->SetVisibility(d.has_value());
    if (d)
    {
      const int x = static_cast<int>(std::lround(std::clamp((*d)[0] + 18, 4.0, std::max(4.0, w - 380))));
      const int y = static_cast<int>(std::lround(std::clamp((*d)[1] + 18, 4.0, std::max(4.0, h - 190))));
      balloon_->SetDisplayPosition(x, y);
    }
  }
}

} // namespace detail
} // namespace tnav::viz
