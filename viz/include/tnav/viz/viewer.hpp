#pragma once
/// @file
/// The interactive viewer: the scene in a window with orbit/pan/zoom, view presets, picking,
/// measuring and toggles on keys. No VTK here.
///
/// Mouse: left drag orbits, shift+left or middle drag pans, wheel or right drag zooms; a left click
/// without a drag selects the target under the cursor (a balloon shows its position and accuracy),
/// a click on a second target measures from the first to it, a click on empty ground clears.
/// Keys: see viewer_help().

#include <tnav/core/inverse.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/viz/render.hpp>
#include <tnav/viz/scene.hpp>

#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tnav::viz
{

/// What separates two selected targets, computed as `tnav inverse` does (core `inverse`).
struct Measurement
{
  std::size_t from = 0; ///< target index
  std::size_t to = 0;   ///< target index
  Inverse inverse;
  /// 1-sigma uncertainty of each measure, when both targets have a covariance (core
  /// `inverse_uncertainty` of the difference's covariance).
  std::optional<InverseUncertainty> sigma;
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
  /// lower left corner, sent through the interactor.
  void click(int x, int y);
  /// A left-button drag from (x0, y0) to (x1, y1) in ten mouse moves (orbits the camera).
  void drag(int x0, int y0, int x1, int y1);

  /// Where target `i` is drawn on the screen now, or nothing when it is behind the camera.
  [[nodiscard]] std::optional<std::array<double, 2>> display_position(std::size_t i) const;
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
