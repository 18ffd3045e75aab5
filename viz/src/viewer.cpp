#include "render_window.hpp"
#include "scene_view.hpp"

#include <tnav/core/time.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/geoid.hpp>
#include <tnav/core/grid.hpp>
#include <tnav/viz/viewer.hpp>

#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkNew.h>
#include <vtkGenericRenderWindowInteractor.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkObjectFactory.h>
#include <vtkRenderWindow.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace tnav::viz
{
namespace
{

struct KeyHelp
{
  const char* keys;
  const char* what;
};

constexpr KeyHelp kKeys[] = {
  {"1 2 3 4", "view from the top, iso, side, from the observer"},
  {"r", "reset: frame the whole survey in the current view"},
  {"f", "fly to the selected target (or the one under the cursor)"},
  {"m", "measure from the observer to the selected target (again: off)"},
  {"l", "labels on/off"},
  {"e", "error ellipsoids on/off"},
  {"o", "lines of sight on/off"},
  {"g", "ground grid on/off"},
  {"c", "raw / calibrated positions"},
  {"k", "legend on/off"},
  {"i", "info overlay on/off"},
  {"[ ]", "play a moving target's track: one fix back, one fix on"},
  {"x", "save a screenshot (PNG)"},
  {"Esc", "clear the selection and the measurement"},
  {"h", "this help on/off"},
  {"q", "quit"},
};

std::string on_off(bool on)
{
  return on ? "on" : "off";
}

} // namespace

std::string viewer_help()
{
  std::string text = "mouse: left drag orbit (never below the horizon),\n"
                     "       shift+left or middle drag pan, right drag zoom,\n"
                     "       wheel zoom towards the cursor;\n"
                     "click a target to select it, a second to measure to it,\n"
                     "the ground to clear; ctrl+click the ground to measure to it\n"
                     "from the selected target (else, or after m, the observer)\n";
  for (const KeyHelp& k : kKeys)
  {
    text += fmt::format("{:<8} {}\n", k.keys, k.what);
  }
  text.pop_back();
  return text;
}

namespace detail
{
class ViewerStyle;
}

struct Viewer::Impl
{
  Impl(SceneData scene, ViewerOptions opts);
  ~Impl();

  void key(const std::string& keysym);
  void select_at(int x, int y, bool ctrl);
  void measure_from_observer();
  void update_selection_texts();
  void set_status(std::string text);
  void save_screenshot();
  void step_track(int direction);
  void wheel(int x, int y, int notches);
  void fly_to();
  void place_help();

  ViewerOptions options;
  std::string method;
  vtkSmartPointer<vtkRenderWindow> window;
  vtkSmartPointer<vtkRenderWindowInteractor> interactor;
  vtkSmartPointer<detail::ViewerStyle> style;
  std::unique_ptr<detail::SceneView> view;
  std::vector<std::size_t> selected;
  std::optional<Measurement> measured;
  static constexpr int kFlightFrames = 8;      ///< frames of the `f` flight in the window
  std::vector<std::array<double, 3>> flight;   ///< the focal points of the last flight (ENU)
  std::optional<std::size_t> observer_end; ///< `m`: the measurement starts at this station
  std::optional<Vector3> ground_end;       ///< ctrl+click: the measurement ends at this ground point
  std::string balloon;
  std::string measurement;
  std::string status;
  bool help = false;
  std::filesystem::path screenshot;
  vtkSmartPointer<vtkTextActor> help_actor;
  vtkSmartPointer<vtkTextActor> measure_actor;
  vtkSmartPointer<vtkTextActor> status_actor;
  std::string stream_health;
  vtkSmartPointer<vtkTextActor> stream_actor; ///< the live stream's health (tnav survey --input)
};

namespace detail
{

// Trackball camera, with VTK's own one-letter keys (wireframe, stereo, exit on 'e', ...) replaced
// by tnav's, and a click without a drag as a pick.
class ViewerStyle : public vtkInteractorStyleTrackballCamera
{
public:
  static ViewerStyle* New();
  vtkTypeMacro(ViewerStyle, vtkInteractorStyleTrackballCamera)

  std::function<void(const std::string&)> on_key;
  std::function<void(int, int, bool)> on_click; // x, y, ctrl held
  std::function<void(int, int, int)> on_wheel;       // x, y, notches (+ towards the scene)
  std::function<void(double, double)> on_orbit;      // degrees of azimuth, of elevation

  void OnMouseWheelForward() override { wheel(1); }
  void OnMouseWheelBackward() override { wheel(-1); }
  // A turntable instead of the trackball: azimuth about the vertical, elevation clamped, no roll.
  void Rotate() override
  {
    if (!on_orbit || Interactor == nullptr || CurrentRenderer == nullptr)
    {
      return;
    }
    const int* p = Interactor->GetEventPosition();
    const int* last = Interactor->GetLastEventPosition();
    const int* size = CurrentRenderer->GetRenderWindow()->GetSize();
    on_orbit((p[0] - last[0]) * 180.0 / std::max(1, size[0]), -(p[1] - last[1]) * 90.0 / std::max(1, size[1]));
    Interactor->Render();
  }
  void Spin() override {} // no roll

  void OnChar() override {}
  void OnKeyPress() override
  {
    if (on_key && Interactor != nullptr && Interactor->GetKeySym() != nullptr)
    {
      on_key(Interactor->GetKeySym());
    }
  }
  void OnLeftButtonDown() override
  {
    Interactor->GetEventPosition(down_);
    vtkInteractorStyleTrackballCamera::OnLeftButtonDown();
  }
  void OnLeftButtonUp() override
  {
    vtkInteractorStyleTrackballCamera::OnLeftButtonUp();
    int up[2];
    Interactor->GetEventPosition(up);
    if (on_click && std::abs(up[0] - down_[0]) <= 3 && std::abs(up[1] - down_[1]) <= 3)
    {
      on_click(up[0], up[1], Interactor->GetControlKey() != 0);
    }
  }

protected:
  ViewerStyle() = default;
  ~ViewerStyle() override = default;

private:
  void wheel(int notches)
  {
    if (on_wheel && Interactor != nullptr)
    {
      const int* p = Interactor->GetEventPosition();
      on_wheel(p[0], p[1], notches);
    }
  }
  int down_[2] = {0, 0};

public:
  ViewerStyle(const ViewerStyle&) = delete;
  void operator=(const ViewerStyle&) = delete;
};

vtkStandardNewMacro(ViewerStyle);

} // namespace detail

Viewer::Impl::Impl(SceneData scene, ViewerOptions opts)
  : options(std::move(opts))
{
  if (options.offscreen)
  {
    window = detail::make_offscreen_window(options.size, &method);
    interactor = vtkSmartPointer<vtkGenericRenderWindowInteractor>::New();
  }
  else
  {
    window = detail::make_onscreen_window(options.size);
    window->SetWindowName(fmt::format("tnav view: {}", scene.session).c_str());
    method = "X11 window";
    interactor = vtkSmartPointer<vtkRenderWindowInteractor>::New();
  }
  view = std::make_unique<detail::SceneView>(std::move(scene), options.scene, options.size);
  window->AddRenderer(view->renderer());

  help_actor = vtkSmartPointer<vtkTextActor>::New();
  help_actor->SetInput(viewer_help().c_str());
  vtkTextProperty* hp = help_actor->GetTextProperty();
  hp->SetFontSize(16);
  hp->SetFontFamilyToCourier();
  hp->SetColor(0.95, 0.95, 0.95);
  hp->SetBackgroundColor(0.02, 0.03, 0.05);
  hp->SetBackgroundOpacity(0.88);
  hp->SetFrame(1);
  hp->SetFrameColor(0.5, 0.55, 0.6);
  // Left-aligned, so that the key column lines up (monospace); the block centred by place_help.
  hp->SetJustificationToLeft();
  hp->SetVerticalJustificationToBottom();
  help_actor->GetPositionCoordinate()->SetCoordinateSystemToDisplay();
  help_actor->VisibilityOff();
  view->renderer()->AddActor2D(help_actor);

  measure_actor = vtkSmartPointer<vtkTextActor>::New();
  vtkTextProperty* mp = measure_actor->GetTextProperty();
  mp->SetFontSize(15);
  mp->SetColor(0.95, 0.95, 0.95);
  mp->SetBackgroundColor(0.02, 0.03, 0.05);
  mp->SetBackgroundOpacity(0.8);
  mp->SetFrame(1);
  mp->SetFrameColor(1, 1, 1);
  mp->SetVerticalJustificationToBottom();
  measure_actor->GetPositionCoordinate()->SetCoordinateSystemToDisplay();
  measure_actor->GetPositionCoordinate()->SetValue(12, 70); // above the scale bar
  measure_actor->VisibilityOff();
  view->renderer()->AddActor2D(measure_actor);

  status_actor = vtkSmartPointer<vtkTextActor>::New();
  vtkTextProperty* sp = status_actor->GetTextProperty();
  sp->SetFontSize(15);
  sp->SetColor(0.95, 0.9, 0.6);
  sp->SetJustificationToCentered();
  status_actor->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  status_actor->GetPositionCoordinate()->SetValue(0.5, 0.02);
  view->renderer()->AddActor2D(status_actor);
  set_status("h: help");

  // Below the north arrow, at the upper right, its lines right-aligned.
  stream_actor = vtkSmartPointer<vtkTextActor>::New();
  vtkTextProperty* tp = stream_actor->GetTextProperty();
  tp->SetFontSize(12);
  tp->SetFontFamilyToCourier();
  tp->SetColor(0.85, 0.95, 0.85);
  tp->SetBackgroundColor(0.02, 0.03, 0.05);
  tp->SetBackgroundOpacity(0.75);
  tp->SetFrame(1);
  tp->SetFrameColor(0.35, 0.45, 0.38);
  tp->SetVerticalJustificationToTop();
  stream_actor->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  stream_actor->GetPositionCoordinate()->SetValue(0.99, 1.0 - 150.0 / std::max(1, options.size.height));
  tp->SetJustificationToRight();
  stream_actor->VisibilityOff();
  view->renderer()->AddActor2D(stream_actor);

  style = vtkSmartPointer<detail::ViewerStyle>::New();
  style->on_key = [this](const std::string& k) { key(k); };
  style->on_click = [this](int x, int y, bool ctrl) { select_at(x, y, ctrl); };
  style->on_wheel = [this](int x, int y, int notches) { wheel(x, y, notches); };
  style->on_orbit = [this](double az, double el) { view->orbit(az, el); };
  view->set_panels({measure_actor.Get(), stream_actor.Get(), help_actor.Get()});
  interactor->SetRenderWindow(window);
  interactor->SetInteractorStyle(style);
  interactor->Initialize();
}

Viewer::Impl::~Impl()
{
  style->on_key = nullptr;
  style->on_click = nullptr;
  style->on_wheel = nullptr;
  style->on_orbit = nullptr;
  window->RemoveRenderer(view->renderer());
}

void Viewer::Impl::set_status(std::string text)
{
  status = std::move(text);
  status_actor->SetInput(status.c_str());
}

void Viewer::Impl::key(const std::string& keysym)
{
  SceneOptions o = view->options();
  auto toggle = [&](bool& flag, const char* name) {
    flag = !flag;
    view->set_options(o);
    set_status(fmt::format("{} {}", name, on_off(flag)));
  };
  auto preset = [&](ViewPreset v) {
    view->apply_view(v);
    set_status(fmt::format("view {}", to_string(view->options().view)));
  };
  if (keysym == "1")
  {
    preset(ViewPreset::top);
  }
  else if (keysym == "2")
  {
    preset(ViewPreset::iso);
  }
  else if (keysym == "3")
  {
    preset(ViewPreset::side);
  }
  else if (keysym == "4")
  {
    preset(ViewPreset::observer);
  }
  else if (keysym == "r")
  {
    preset(view->options().view);
  }
  else if (keysym == "f")
  {
    fly_to();
  }
  else if (keysym == "m")
  {
    measure_from_observer();
  }
  else if (keysym == "l")
  {
    toggle(o.labels, "labels");
  }
  else if (keysym == "e")
  {
    toggle(o.ellipsoids, "ellipsoids");
  }
  else if (keysym == "o")
  {
    toggle(o.lines_of_sight, "lines of sight");
  }
  else if (keysym == "g")
  {
    toggle(o.grid, "grid");
  }
  else if (keysym == "k")
  {
    toggle(o.legend, "legend");
  }
  else if (keysym == "i")
  {
    toggle(o.info, "info");
  }
  else if (keysym == "c")
  {
    o.raw = !o.raw;
    view->set_options(o);
    update_selection_texts(); // positions moved
    set_status(o.raw ? "showing raw positions" : "showing calibrated positions");
  }
  else if (keysym == "h")
  {
    help = !help;
    help_actor->SetVisibility(help);
    place_help();
    set_status(fmt::format("help {}", on_off(help)));
  }
  else if (keysym == "Escape")
  {
    selected.clear();
    observer_end.reset();
    ground_end.reset();
    update_selection_texts();
    set_status("selection cleared");
  }
  else if (keysym == "bracketright" || keysym == "bracketleft")
  {
    step_track(keysym == "bracketright" ? 1 : -1);
  }
  else if (keysym == "x")
  {
    save_screenshot();
  }
  else if (keysym == "q")
  {
    set_status("quit");
    interactor->TerminateApp();
    return;
  }
  else
  {
    return; // not one of ours: nothing changes
  }
  interactor->Render();
}

void Viewer::Impl::place_help()
{
  if (!help)
  {
    return;
  }
  help_actor->SetDisplayPosition(0, 0);
  double b[4];
  help_actor->GetBoundingBox(view->renderer(), b);
  const int* size = view->renderer()->GetSize();
  help_actor->SetDisplayPosition(static_cast<int>(std::lround(std::max(0.0, 0.5 * (size[0] - (b[1] - b[0]))))),
    static_cast<int>(std::lround(std::max(0.0, 0.5 * (size[1] - (b[3] - b[2]))))));
}

void Viewer::Impl::wheel(int x, int y, int notches)
{
  view->zoom_at(x, y, std::pow(1.25, notches));
  interactor->Render();
}

void Viewer::Impl::fly_to()
{
  std::optional<std::size_t> target;
  if (!selected.empty())
  {
    target = selected.back();
  }
  else
  {
    const int* p = interactor->GetEventPosition();
    target = view->pick_target(p[0], p[1]);
  }
  if (!target)
  {
    set_status("f: select a target first (or point at one)");
    return;
  }
  const Vector3 to = view->shown_enu(*target);
  flight.clear();
  if (!options.offscreen)
  {
    // In the window, a short flight: the focal point eased from where it is to the target over a
    // few frames (scripts and tests off-screen jump there).
    double fp[3];
    view->renderer()->GetActiveCamera()->GetFocalPoint(fp);
    const Vector3 from(fp[0], fp[1], fp[2]);
    for (int k = 1; k < kFlightFrames; ++k)
    {
      const double s = 0.5 - 0.5 * std::cos(std::numbers::pi * k / kFlightFrames);
      const Vector3 at = from + (to - from) * s;
      view->centre_on(at);
      flight.push_back({at.x(), at.y(), at.z()});
      window->Render();
    }
  }
  view->centre_on(to);
  flight.push_back({to.x(), to.y(), to.z()});
  set_status(fmt::format("centred on {}", view->data().targets[*target].name));
}

void Viewer::Impl::select_at(int x, int y, bool ctrl)
{
  if (ctrl)
  {
    const std::optional<Vector3> ground = view->pick_ground(x, y);
    if (!ground)
    {
      set_status("ctrl+click: no ground there");
    }
    else if (selected.empty() && view->data().observers.empty())
    {
      set_status("ctrl+click: select a target to measure from first");
    }
    else
    {
      ground_end = ground;
      update_selection_texts();
      set_status("measured to the ground point");
    }
    interactor->Render();
    return;
  }
  const std::optional<std::size_t> hit = view->pick_target(x, y);
  observer_end.reset();
  ground_end.reset();
  if (!hit)
  {
    selected.clear();
  }
  else if (selected.size() == 1 && selected.front() != *hit)
  {
    selected.push_back(*hit);
  }
  else
  {
    selected = {*hit};
  }
  update_selection_texts();
  set_status(hit ? fmt::format("selected {}", view->data().targets[*hit].name) : "selection cleared");
  interactor->Render();
}

void Viewer::Impl::measure_from_observer()
{
  if (observer_end)
  {
    observer_end.reset();
    update_selection_texts();
    set_status("measure from the observer off");
    return;
  }
  if (selected.empty())
  {
    set_status("m: select a target first");
    return;
  }
  const std::size_t stations = view->data().observers.size();
  if (stations == 0)
  {
    set_status("m: no observer in this scene");
    return;
  }
  // From the station the target was shot from (its line of sight starts there).
  const std::size_t target = selected.back();
  const std::size_t station = view->data().targets[target].station;
  observer_end = station < stations ? station : 0;
  selected = {target};
  ground_end.reset();
  update_selection_texts();
  set_status(fmt::format("measured from the observer to {}", view->data().targets[target].name));
}

void Viewer::Impl::update_selection_texts()
{
  view->set_selection(selected);
  balloon.clear();
  measurement.clear();
  measured.reset();
  if (!selected.empty())
  {
    const std::size_t i = selected.back();
    const SceneTarget& t = view->data().targets[i];
    const Geodetic g = view->shown_geodetic(i);
    const Vector3& e = view->shown_enu(i);
    balloon = fmt::format("{}  ({})\nlat {:.8f}°  lon {:.8f}°  h {:.3f} m\n", t.name,
      view->shown_raw(i) || t.state != TargetState::calibrated ? "raw" : "calibrated", g.lat, g.lon, g.h);
    if (const auto& sessions = view->data().sessions; sessions.size() > 1 && t.session < sessions.size())
    {
      balloon += fmt::format("session {} ({})\n", sessions[t.session].name, sessions[t.session].file);
    }
    try
    {
      const Geoid& geoid = Geoid::egm96();
      balloon += fmt::format("H {:.3f} m above the geoid {}\n", g.h - geoid.separation(g.lat, g.lon), geoid.name());
    }
    catch (const Error& error)
    {
      balloon += fmt::format("H: no geoid ({})\n", error.what());
    }
    try
    {
      // Every target in the one grid of the session, that of its origin (core session_grid).
      const SessionGrid zone = session_grid(view->data().frame_origin());
      const GridReference grid = grid_reference(g, zone.zone, zone.north);
      balloon += fmt::format("UTM {} E {:.1f} N {:.1f} (the session's zone)\nMGRS {}\n", grid.zone_name(),
        grid.easting, grid.northing, grid.mgrs);
    }
    catch (const Error&)
    {
      balloon += "UTM/MGRS: none at this latitude\n";
    }
    balloon += fmt::format("ENU {:.2f} {:.2f} {:.2f} m", e.x(), e.y(), e.z());
    if (t.covariance_enu)
    {
      const Accuracy a = accuracy(*t.covariance_enu);
      balloon += fmt::format("\nCE90 {:.2f} m  LE90 {:.2f} m", a.ce90, a.le90);
    }
    if (const std::optional<double> blocked = view->sight_blocked_at(i))
    {
      balloon += fmt::format("\nline of sight blocked by terrain at {:.0f} m", *blocked);
    }
  }
  // The measurement's ends: a target, the observer's station (`m`, or a ground point picked with
  // nothing selected), a ground point (ctrl+click).
  struct End
  {
    MeasureEnd kind = MeasureEnd::target;
    std::size_t index = 0;
    Vector3 enu;
    Geodetic position;
    std::string name;
  };
  const SceneData& data = view->data();
  auto target_end = [&](std::size_t i) { return End{MeasureEnd::target, i, view->shown_enu(i), view->shown_geodetic(i), data.targets[i].name}; };
  auto observer_at = [&](std::size_t s) {
    return End{MeasureEnd::observer, s, view->station_enu(s), data.observers[s].position,
      data.observers.size() > 1 ? fmt::format("observer {}", s + 1) : std::string("observer")};
  };
  std::optional<End> from;
  std::optional<End> to;
  if (ground_end)
  {
    const Geodetic g = view->frame().geodetic(*ground_end);
    const bool terrain = data.ground && data.ground->heights;
    to = End{MeasureEnd::ground, 0, *ground_end, g,
      fmt::format("{} point {:.8f}° {:.8f}° h {:.3f} m", terrain ? "terrain" : "ground", g.lat, g.lon, g.h)};
    if (observer_end || selected.empty())
    {
      from = observer_at(observer_end.value_or(0));
    }
    else
    {
      from = target_end(selected.back());
    }
  }
  else if (observer_end && !selected.empty())
  {
    from = observer_at(*observer_end);
    to = target_end(selected.back());
  }
  else if (selected.size() == 2)
  {
    from = target_end(selected[0]);
    to = target_end(selected[1]);
  }
  if (from && to)
  {
    Measurement m;
    m.from = from->index;
    m.to = to->index;
    m.from_kind = from->kind;
    m.to_kind = to->kind;
    m.from_position = from->position;
    m.to_position = to->position;
    const Geodetic& a = m.from_position;
    const Geodetic& b = m.to_position;
    m.inverse = inverse(a, b);
    std::optional<Covariance3> cov;
    const bool targets = from->kind == MeasureEnd::target && to->kind == MeasureEnd::target;
    if (targets)
    {
      const auto& ca = data.targets[m.from].covariance_enu;
      const auto& cb = data.targets[m.to].covariance_enu;
      if (options.difference_covariance)
      {
        cov = options.difference_covariance(m.from, m.to);
      }
      if (!cov && ca && cb)
      {
        cov = *ca + *cb; // independent errors: the caller knows better when they share a set-up
      }
    }
    else if (from->kind == MeasureEnd::target || to->kind == MeasureEnd::target)
    {
      // The station and the picked point are taken as known: the target's own error is the measure's.
      cov = data.targets[from->kind == MeasureEnd::target ? m.from : m.to].covariance_enu;
    }
    if (cov)
    {
      m.sigma = inverse_uncertainty(LocalFrame(a).enu(b), *cov);
    }
    auto pm = [&](double s, const char* unit, int digits) {
      return m.sigma && std::isfinite(s) ? fmt::format("  ± {:.{}f} {}", s, digits, unit) : std::string();
    };
    measurement = fmt::format("{} -> {}\n"
                              "slant range        {:.6f} m{}\n"
                              "horizontal range   {:.6f} m{}\n"
                              "height difference  {:.6f} m{}\n"
                              "azimuth            {:.10f} deg{}\n"
                              "elevation          {:.10f} deg{}",
      from->name, to->name, m.inverse.slant_range, pm(m.sigma ? m.sigma->slant_range : 0, "m", 3),
      m.inverse.horizontal_range, pm(m.sigma ? m.sigma->horizontal_range : 0, "m", 3), m.inverse.height_difference,
      pm(m.sigma ? m.sigma->height_difference : 0, "m", 3), m.inverse.azimuth,
      pm(m.sigma ? m.sigma->azimuth : 0, "deg", 4), m.inverse.elevation, pm(m.sigma ? m.sigma->elevation : 0, "deg", 4));
    if (m.sigma)
    {
      measurement += "\n(± 1 sigma)";
    }
    measured = m;
    view->set_measurement_line(std::array<Vector3, 2>{from->enu, to->enu}, to->kind == MeasureEnd::ground);
  }
  else
  {
    view->set_measurement_line(std::nullopt);
  }
  view->set_balloon(selected.empty() ? std::nullopt : std::optional<std::size_t>(selected.back()), balloon);
  measure_actor->SetInput(measurement.c_str());
  measure_actor->SetVisibility(!measurement.empty());
}

void Viewer::Impl::step_track(int direction)
{
  const std::vector<double>& times = view->track_times();
  if (times.empty())
  {
    set_status("no tracks to play");
    return;
  }
  // Steps through the fixes' times; past the last (or before the first) the whole tracks show.
  std::ptrdiff_t k = -1;
  if (const auto t = view->track_time())
  {
    k = std::lower_bound(times.begin(), times.end(), *t) - times.begin();
  }
  const auto n = static_cast<std::ptrdiff_t>(times.size());
  k = k < 0 ? (direction > 0 ? 0 : n - 1) : k + direction;
  if (k < 0 || k >= n)
  {
    view->set_track_time(std::nullopt);
    set_status("tracks: whole");
    return;
  }
  view->set_track_time(times[static_cast<std::size_t>(k)]);
  set_status(fmt::format("track time {} ({} of {})", format_time_iso8601(times[static_cast<std::size_t>(k)]), k + 1, n));
}

void Viewer::Impl::save_screenshot()
{
  std::filesystem::path file;
  for (int n = 1;; ++n)
  {
    file = options.screenshot_dir / fmt::format("{}-{}.png", options.screenshot_stem, n);
    std::error_code ec;
    if (!std::filesystem::exists(file, ec))
    {
      break;
    }
  }
  // The status line would show in the picture: clear it first.
  set_status("");
  window->Render();
  try
  {
    detail::write_png(window, file);
    screenshot = file;
    set_status(fmt::format("screenshot: {}", file.string()));
  }
  catch (const RenderError& e)
  {
    set_status(e.what());
  }
}

Viewer::Viewer(SceneData scene, ViewerOptions options)
  : impl_(std::make_unique<Impl>(std::move(scene), std::move(options)))
{
}

Viewer::~Viewer() = default;
Viewer::Viewer(Viewer&&) noexcept = default;
Viewer& Viewer::operator=(Viewer&&) noexcept = default;

void Viewer::run()
{
  impl_->window->Render();
  impl_->interactor->Start();
}

void Viewer::render()
{
  impl_->window->Render();
}

void Viewer::press_key(std::string_view keysym)
{
  const std::string k(keysym);
  const char code = k.size() == 1 ? k[0]
    : k == "Escape"                ? '\x1b'
    : k == "bracketleft"           ? '['
    : k == "bracketright"          ? ']'
                                   : '\0';
  impl_->interactor->SetEventInformation(0, 0, 0, 0, code, 0, k.c_str());
  impl_->interactor->InvokeEvent(vtkCommand::KeyPressEvent, nullptr);
  impl_->interactor->InvokeEvent(vtkCommand::CharEvent, nullptr);
  impl_->interactor->InvokeEvent(vtkCommand::KeyReleaseEvent, nullptr);
}

void Viewer::wheel(int x, int y, int notches)
{
  impl_->interactor->SetEventInformation(x, y, 0, 0, 0, 0, nullptr);
  for (int k = 0; k < std::abs(notches); ++k)
  {
    impl_->interactor->InvokeEvent(
      notches > 0 ? vtkCommand::MouseWheelForwardEvent : vtkCommand::MouseWheelBackwardEvent, nullptr);
  }
}

namespace
{

std::vector<std::pair<std::string, ScreenBox>> boxes(const std::vector<detail::DrawnLabel>& labels)
{
  std::vector<std::pair<std::string, ScreenBox>> out;
  for (const detail::DrawnLabel& l : labels)
  {
    out.emplace_back(l.text, l.rect);
  }
  return out;
}

} // namespace

std::optional<ScreenBox> Viewer::balloon_box() const
{
  return impl_->view->balloon_rect();
}

std::optional<ScreenBox> Viewer::measurement_box() const
{
  return impl_->view->text_rect(impl_->measure_actor);
}

std::vector<std::pair<std::string, ScreenBox>> Viewer::drawn_labels() const
{
  return boxes(impl_->view->drawn_labels());
}

std::vector<std::pair<std::string, ScreenBox>> Viewer::drawn_grid_labels() const
{
  return boxes(impl_->view->drawn_grid_labels());
}

CameraPose Viewer::camera_pose() const
{
  const detail::SceneView& v = *impl_->view;
  CameraPose c;
  c.elevation_deg = v.camera_elevation();
  const Vector3 r = v.camera_right();
  const Vector3 u = v.camera_up();
  c.right = {r.x(), r.y(), r.z()};
  c.up = {u.x(), u.y(), u.z()};
  return c;
}

std::optional<std::array<double, 2>> Viewer::display_of(const std::array<double, 3>& enu) const
{
  return impl_->view->display_of(Vector3(enu[0], enu[1], enu[2]));
}

std::uintptr_t Viewer::x_window() const
{
  return impl_->options.offscreen ? 0 : reinterpret_cast<std::uintptr_t>(impl_->window->GetGenericWindowId());
}

void Viewer::click(int x, int y, bool ctrl)
{
  impl_->interactor->SetEventInformation(x, y, ctrl ? 1 : 0, 0, 0, 0, nullptr);
  impl_->interactor->InvokeEvent(vtkCommand::LeftButtonPressEvent, nullptr);
  impl_->interactor->InvokeEvent(vtkCommand::LeftButtonReleaseEvent, nullptr);
}

void Viewer::drag(int x0, int y0, int x1, int y1)
{
  impl_->interactor->SetEventInformation(x0, y0, 0, 0, 0, 0, nullptr);
  impl_->interactor->InvokeEvent(vtkCommand::LeftButtonPressEvent, nullptr);
  constexpr int kSteps = 10;
  for (int k = 1; k <= kSteps; ++k)
  {
    impl_->interactor->SetEventInformation(x0 + (x1 - x0) * k / kSteps, y0 + (y1 - y0) * k / kSteps, 0, 0, 0, 0, nullptr);
    impl_->interactor->InvokeEvent(vtkCommand::MouseMoveEvent, nullptr);
  }
  impl_->interactor->InvokeEvent(vtkCommand::LeftButtonReleaseEvent, nullptr);
}

std::optional<std::array<double, 2>> Viewer::display_position(std::size_t i) const
{
  if (i >= impl_->view->data().targets.size())
  {
    return std::nullopt;
  }
  return impl_->view->display_of(impl_->view->shown_enu(i));
}

std::optional<std::array<double, 3>> Viewer::ground_at(int x, int y) const
{
  const std::optional<Vector3> g = impl_->view->pick_ground(x, y);
  if (!g)
  {
    return std::nullopt;
  }
  return std::array<double, 3>{g->x(), g->y(), g->z()};
}

const LocalFrame& Viewer::frame() const
{
  return impl_->view->frame();
}

std::vector<std::array<double, 3>> Viewer::last_flight() const
{
  return impl_->flight;
}

std::vector<std::size_t> Viewer::selection() const
{
  return impl_->selected;
}

std::optional<Measurement> Viewer::measurement() const
{
  return impl_->measured;
}

std::string Viewer::balloon_text() const
{
  return impl_->balloon;
}

std::string Viewer::measurement_text() const
{
  return impl_->measurement;
}

std::string Viewer::help_text() const
{
  return impl_->help ? viewer_help() : std::string();
}

std::string Viewer::status_text() const
{
  return impl_->status;
}

void Viewer::set_stream_health(std::string text)
{
  Impl& p = *impl_;
  if (text == p.stream_health)
  {
    return;
  }
  p.stream_health = std::move(text);
  p.stream_actor->SetInput(p.stream_health.c_str());
  p.stream_actor->SetVisibility(p.stream_health.empty() ? 0 : 1);
  p.window->Render();
}

std::string Viewer::stream_health_text() const
{
  return impl_->stream_health;
}

const SceneOptions& Viewer::scene_options() const
{
  return impl_->view->options();
}

std::filesystem::path Viewer::last_screenshot() const
{
  return impl_->screenshot;
}

void Viewer::run(const std::function<bool()>& tick, int interval_ms)
{
  Impl& p = *impl_;
  bool stopped = false;
  vtkNew<vtkCallbackCommand> on_timer;
  struct TimerState
  {
    const std::function<bool()>* tick;
    vtkRenderWindowInteractor* interactor;
    bool* stopped;
  } state{&tick, p.interactor, &stopped};
  on_timer->SetClientData(&state);
  on_timer->SetCallback([](vtkObject*, unsigned long, void* client, void*) {
    auto* s = static_cast<TimerState*>(client);
    if (*s->stopped)
    {
      return;
    }
    if (!(*s->tick)())
    {
      *s->stopped = true;
      s->interactor->TerminateApp();
    }
  });
  const unsigned long observer = p.interactor->AddObserver(vtkCommand::TimerEvent, on_timer);
  const int timer = p.interactor->CreateRepeatingTimer(static_cast<unsigned long>(std::max(1, interval_ms)));
  p.window->Render();
  p.interactor->Start();
  p.interactor->DestroyTimer(timer);
  p.interactor->RemoveObserver(observer);
}

void Viewer::set_scene(SceneData scene,
  std::function<std::optional<Covariance3>(std::size_t from, std::size_t to)> difference_covariance)
{
  Impl& p = *impl_;
  auto next = std::make_unique<detail::SceneView>(std::move(scene), p.view->options(), p.options.size);
  // In the window first: where a target is drawn depends on the renderer's size.
  p.window->RemoveRenderer(p.view->renderer());
  p.window->AddRenderer(next->renderer());
  vtkCamera* camera = next->renderer()->GetActiveCamera();
  vtkNew<vtkCamera> framed;
  framed->DeepCopy(camera);
  camera->DeepCopy(p.view->renderer()->GetActiveCamera());
  // The old camera is kept only if it shows every target of the new scene.
  const int* size = next->renderer()->GetSize();
  bool all_in_view = next->frame().origin() == p.view->frame().origin();
  for (std::size_t i = 0; all_in_view && i < next->data().targets.size(); ++i)
  {
    const auto d = next->display_of(next->shown_enu(i));
    all_in_view = d && (*d)[0] >= 0 && (*d)[0] <= size[0] && (*d)[1] >= 0 && (*d)[1] <= size[1];
  }
  if (all_in_view)
  {
    next->renderer()->ResetCameraClippingRange();
  }
  else
  {
    camera->DeepCopy(framed);
  }
  for (vtkTextActor* actor : {p.help_actor.Get(), p.measure_actor.Get(), p.status_actor.Get(), p.stream_actor.Get()})
  {
    p.view->renderer()->RemoveActor2D(actor);
    next->renderer()->AddActor2D(actor);
  }
  p.view = std::move(next);
  p.view->set_panels({p.measure_actor.Get(), p.stream_actor.Get(), p.help_actor.Get()});
  p.options.difference_covariance = std::move(difference_covariance);
  p.selected.clear();
  p.observer_end.reset();
  p.ground_end.reset();
  p.update_selection_texts();
  p.window->Render();
}

const SceneData& Viewer::scene() const
{
  return impl_->view->data();
}

void Viewer::save_screenshot(const std::filesystem::path& png)
{
  Impl& p = *impl_;
  const std::string status = p.status;
  p.set_status("");
  p.window->Render();
  detail::write_png(p.window, png);
  p.screenshot = png;
  p.set_status(status);
  p.window->Render();
}

} // namespace tnav::viz
