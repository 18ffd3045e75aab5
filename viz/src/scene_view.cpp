// SceneView's construction, frame, extent and options; SceneData and ViewPreset (scene.hpp). The
// rest of SceneView is in the scene_*.cpp files that scene_view_parts.hpp lists.
#include "scene_view.hpp"

#include <tnav/core/error.hpp>

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkAxesActor.h>
#include <vtkCallbackCommand.h>
#include <vtkLegendBoxActor.h>
#include <vtkPolyData.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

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

std::array<double, 3> session_colour(std::size_t i)
{
  // Okabe-Ito's sky blue, orange, reddish purple and bluish green, then a light grey and a light
  // blue: none is the selection's red or the reference points' yellow.
  static constexpr std::array<std::array<double, 3>, 6> kColours{{
    {0.337, 0.706, 0.914},
    {0.902, 0.624, 0.0},
    {0.800, 0.475, 0.655},
    {0.0, 0.620, 0.451},
    {0.85, 0.86, 0.88},
    {0.55, 0.62, 1.0},
  }};
  return kColours[i % kColours.size()];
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
  build_ground();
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
    static_cast<SceneView*>(self)->update_ground_detail();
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

void SceneView::set_options(const SceneOptions& options)
{
  const bool legend_changed = options.ellipsoids != options_.ellipsoids ||
                              options.ellipsoid_scale != options_.ellipsoid_scale ||
                              options.lines_of_sight != options_.lines_of_sight;
  options_ = options;
  if (legend_changed)
  {
    build_legend(); // it lists what is drawn
  }
  grid_actor_->SetVisibility(options_.grid);
  grid_labels_->SetVisibility(options_.grid);
  label_actor_->SetVisibility(options_.labels);
  sight_actor_->SetVisibility(options_.lines_of_sight);
  if (blocked_actor_)
  {
    blocked_actor_->SetVisibility(options_.lines_of_sight);
  }
  ellipsoid_actor_->SetVisibility(options_.ellipsoids);
  disc_actor_->SetVisibility(options_.ellipsoids);
  rim_actor_->SetVisibility(options_.ellipsoids);
  legend_->SetVisibility(options_.legend);
  info_->SetVisibility(options_.info);
  refresh_targets();
}

} // namespace detail
} // namespace tnav::viz
