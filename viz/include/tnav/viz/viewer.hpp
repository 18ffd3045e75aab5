#pragma once
/// @file
/// The interactive viewer: the scene in a window with orbit/pan/zoom, view presets, picking,
/// measuring and toggles on keys. No VTK here.
///
/// Mouse: left drag orbits (a turntable: elevation between a few degrees above the ground and
/// straight down, no roll), shift+left or middle drag pans, the wheel zooms towards the point
/// under the cursor, right drag zooms; a left click
/// without a drag selects the target under the cursor (a balloon shows its position and accuracy),
/// a click on a second target measures from the first to it, a click on empty ground clears.
/// Keys: see viewer_help().

#include <tnav/core/geodesy.hpp>
#include <tnav/core/inverse.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/viz/render.hpp>
#include <tnav/viz/scene.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace tnav::viz
{

/// What separates two selected targets, computed as `tnav inverse` does (core `inverse`).
/// What an end of a measurement is: a target, the observer's station, a point picked on the
/// ground (the terrain, or the grid's plane without a height model).
enum class MeasureEnd
{
  target,
  observer,
  ground,
};

struct Measurement
{
  std::size_t from = 0; ///< target index (an observer end: its station's index; a ground end: 0)
  std::size_t to = 0;   ///< target index (the same)
  Inverse inverse;
  /// 1-sigma uncertainty of each measure, when both targets have a covariance (core
  /// `inverse_uncertainty` of the difference's covariance); from or to the observer or a ground
  /// point, that of the target's covariance alone (the station and the picked point taken as known).
  std::optional<InverseUncertainty> sigma;
  MeasureEnd from_kind = MeasureEnd::target;
  MeasureEnd to_kind = MeasureEnd::target;
  Geodetic from_position; ///< the two ends as measured (a ground point from the scene's ENU frame)
  Geodetic to_position;
};

/// A rectangle on the window: pixels from the lower left corner.
struct ScreenBox
{
  double x0 = 0;
  double y0 = 0;
  double x1 = 0;
  double y1 = 0;
  [[nodiscard]] bool overlaps(const ScreenBox& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

/// The camera's orientation: its elevation seen from the focal point (degrees; 90 straight down)
/// and its right and up vectors (ENU). No roll: right is horizontal.
struct CameraPose
{
  double elevation_deg = 0;
  std::array<double, 3> right{};
  std::array<double, 3> up{};
};

struct ViewerOptions
{
  SceneOptions scene;
  ImageSize size;
  /// Where the screenshot key writes `<stem>-<n>.png` (n = 1, 2, ...: the first free one).
  std::filesystem::path screenshot_dir = ".";
  std::string screenshot_stem = "tnav";
  /// Render off-screen (EGL) with an interactor that has no event loop: for tests and scripts,
  /// which drive it through press_key() and click(). Otherwise an X window (needs a display).
  bool offscreen = false;
  /// The covariance of (to - from) in from's ENU frame (square metres), when the caller knows it
  /// better than the sum of the two targets' covariances (shared systematic errors cancel).
  std::function<std::optional<Covariance3>(std::size_t from, std::size_t to)> difference_covariance;
};

/// Every key of the viewer and what it does, one per line (the `h` overlay shows this text).
[[nodiscard]] std::string viewer_help();

/// One viewer window. Move-only. Throws RenderError from the constructor when no window can be
/// had (no X display for an on-screen window; neither EGL nor a display off-screen).
class Viewer
{
public:
  Viewer(SceneData scene, ViewerOptions options);
  ~Viewer();
  Viewer(Viewer&&) noexcept;
  Viewer& operator=(Viewer&&) noexcept;
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  /// Runs the event loop until the window is closed or `q` is pressed (on-screen only).
  void run();
  /// Renders once.
  void render();

  /// A key press with this X keysym ("1", "h", "Escape", ...) sent through the interactor.
  void press_key(std::string_view keysym);
  /// A left click (press and release, no motion) at display position (x, y), pixels from the
  /// lower left corner, sent through the interactor; with `ctrl` held (a ctrl+click: measure to
  /// the ground point there).
  void click(int x, int y, bool ctrl = false);
  /// A left-button drag from (x0, y0) to (x1, y1) in ten mouse moves (orbits the camera).
  void drag(int x0, int y0, int x1, int y1);
  /// Mouse-wheel notches at (x, y) (positive: towards the scene), through the interactor.
  void wheel(int x, int y, int notches);

  /// Where things are drawn at the last render (pixels from the lower left): the balloon, the
  /// measurement panel, the target and reference labels kept by the declutter, the grid labels.
  [[nodiscard]] std::optional<ScreenBox> balloon_box() const;
  [[nodiscard]] std::optional<ScreenBox> measurement_box() const;
  [[nodiscard]] std::vector<std::pair<std::string, ScreenBox>> drawn_labels() const;
  [[nodiscard]] std::vector<std::pair<std::string, ScreenBox>> drawn_grid_labels() const;
  [[nodiscard]] CameraPose camera_pose() const;
  /// The display position of an ENU point now (nothing behind the camera).
  [[nodiscard]] std::optional<std::array<double, 2>> display_of(const std::array<double, 3>& enu) const;
  /// The X window's id (0 off-screen), for tests that send it X events.
  [[nodiscard]] std::uintptr_t x_window() const;

  /// Where target `i` is drawn on the screen now, or nothing when it is behind the camera.
  [[nodiscard]] std::optional<std::array<double, 2>> display_position(std::size_t i) const;
  /// The point on the ground (the terrain, else the grid's plane) under display position (x, y),
  /// in the scene's ENU frame, as a ctrl+click picks it.
  [[nodiscard]] std::optional<std::array<double, 3>> ground_at(int x, int y) const;
  /// The scene's ENU frame (ground points' geodetic positions come from it).
  [[nodiscard]] const LocalFrame& frame() const;
  /// The focal points (ENU) of the frames the last `f` drew: in the window a few, eased from where
  /// the view was to the target (the last one); off-screen the target alone.
  [[nodiscard]] std::vector<std::array<double, 3>> last_flight() const;
  /// Selected targets, in the order they were clicked (at most two).
  [[nodiscard]] std::vector<std::size_t> selection() const;
  [[nodiscard]] std::optional<Measurement> measurement() const;
  /// Texts shown on screen now (empty when hidden).
  [[nodiscard]] std::string balloon_text() const;
  [[nodiscard]] std::string measurement_text() const;
  [[nodiscard]] std::string help_text() const;
  /// The one-line message of the last key ("labels off", "screenshot: ...").
  [[nodiscard]] std::string status_text() const;
  [[nodiscard]] const SceneOptions& scene_options() const;
  /// The last screenshot written, or empty.
  [[nodiscard]] std::filesystem::path last_screenshot() const;

  // Live updates (tnav survey): the caller's thread is the one that built the viewer; other
  // threads hand it work through their own queue, which `tick` drains.

  /// Runs the event loop as run() does, and calls `tick` every `interval_ms` milliseconds on this
  /// thread (a repeating VTK timer) until it returns false or the window is closed. On-screen only.
  void run(const std::function<bool()>& tick, int interval_ms);
  /// Shows another scene (e.g. with one more target) with the current options. The camera stays
  /// where it is when every target of the new scene is in the window, else it goes back to the
  /// current view preset. The selection is cleared. `difference_covariance` replaces the option of
  /// that name (its indices are the new scene's).
  void set_scene(SceneData scene,
    std::function<std::optional<Covariance3>(std::size_t from, std::size_t to)> difference_covariance = {});
  /// The scene shown now.
  [[nodiscard]] const SceneData& scene() const;
  /// Shows a live stream's health (lines of text) at the upper right, below the north arrow, and
  /// renders; empty hides it. It stays across set_scene and is in the screenshots.
  void set_stream_health(std::string text);
  /// The stream's health shown now (empty when hidden).
  [[nodiscard]] std::string stream_health_text() const;
  /// Writes the window's picture as it is now to `png` (the status line left out). Throws
  /// RenderError when the file cannot be written.
  void save_screenshot(const std::filesystem::path& png);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace tnav::viz
