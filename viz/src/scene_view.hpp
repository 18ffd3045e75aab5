#pragma once
/// @file
/// The VTK side of a scene (internal): one renderer holding everything tnav/viz/scene.hpp
/// describes, and what the snapshot and the viewer need to change it afterwards.
/// Defined in scene_view.cpp and the scene_*.cpp files that scene_view_parts.hpp lists.

#include <tnav/core/geodesy.hpp>
#include <tnav/viz/render.hpp>
#include <tnav/viz/scene.hpp>
#include <tnav/viz/viewer.hpp>

#include <vtkNew.h>
#include <vtkSmartPointer.h>

#include <array>
#include <optional>
#include <string>
#include <vector>

class vtkActor;
class vtkActor2D;
class vtkAxesActor;
class vtkCallbackCommand;
class vtkLegendBoxActor;
class vtkPolyData;
class vtkPolyDataMapper;
class vtkRenderer;
class vtkTextActor;

namespace tnav::viz::detail
{

/// An RGB colour, components in [0, 1].
struct Colour
{
  double r = 0;
  double g = 0;
  double b = 0;
};

/// The colour scheme (Okabe-Ito, readable by colour-blind viewers, on a dark background).
namespace palette
{
inline constexpr Colour raw{0.902, 0.624, 0.0};          // orange
inline constexpr Colour calibrated{0.0, 0.620, 0.451};   // bluish green
inline constexpr Colour selected{0.937, 0.231, 0.173};   // red
inline constexpr Colour reference{0.941, 0.894, 0.259};  // yellow
inline constexpr Colour observer{0.337, 0.706, 0.914};   // sky blue
inline constexpr Colour sight{0.80, 0.82, 0.86};         // light grey
inline constexpr Colour blocked{0.95, 0.10, 0.08};       // red: a line of sight below the terrain
inline constexpr Colour grid{0.42, 0.45, 0.50};
inline constexpr Colour text{0.93, 0.94, 0.95};
inline constexpr Colour background_top{0.07, 0.09, 0.12};
inline constexpr Colour background_bottom{0.20, 0.23, 0.28};
} // namespace palette

/// Glyph sizes in screen pixels: they do not grow or shrink with the zoom, so a target stays
/// visible zoomed out and never hides its (sub-metre) ellipsoid zoomed in.
inline constexpr double kTargetRadiusPx = 4;
inline constexpr double kHaloRadiusPx = 11;
inline constexpr double kReferenceSidePx = 11;
inline constexpr double kObserverConePx = 22; ///< the observer cone's length

/// The camera's elevation is kept between this (degrees above the horizontal, seen from the
/// focal point) and straight down; it never rolls.
inline constexpr double kMinElevationDeg = 3;

/// Target and reference labels: font size and margin (pixels).
inline constexpr int kLabelFontSize = 14;
inline constexpr int kLabelMargin = 3;

/// A rectangle on the screen: display pixels, origin lower left (the viewer's ScreenBox).
using ScreenRect = ScreenBox;

/// A label as drawn at the last render: its text and rectangle.
struct DrawnLabel
{
  std::string text;
  ScreenRect rect;
};

/// A round number (1, 2 or 5 times a power of ten) close to `x` and not above it.
[[nodiscard]] double nice_floor(double x);
/// "250 m", "1.5 km".
[[nodiscard]] std::string format_distance(double metres);

class SceneView
{
public:
  SceneView(SceneData data, SceneOptions options, ImageSize size);
  ~SceneView();
  SceneView(const SceneView&) = delete;
  SceneView& operator=(const SceneView&) = delete;

  [[nodiscard]] vtkRenderer* renderer() const { return renderer_; }
  [[nodiscard]] const SceneData& data() const { return data_; }
  [[nodiscard]] const SceneOptions& options() const { return options_; }
  [[nodiscard]] const LocalFrame& frame() const { return frame_; }
  [[nodiscard]] double grid_spacing() const { return grid_spacing_; }

  /// Applies every flag of `options` (visibility, raw/calibrated positions); not the view.
  void set_options(const SceneOptions& options);
  /// Moves the camera to a preset and remembers it as the current view.
  void apply_view(ViewPreset view);

  /// The position drawn for target `i` (raw or calibrated, as the options say), ENU and geodetic.
  [[nodiscard]] const Vector3& shown_enu(std::size_t i) const { return target_enu_.at(i); }
  [[nodiscard]] Geodetic shown_geodetic(std::size_t i) const;
  /// Whether target `i` is drawn at its raw position.
  [[nodiscard]] bool shown_raw(std::size_t i) const;

  /// Display coordinates (pixels, origin lower left) of an ENU point, or nothing when it is behind
  /// the camera.
  [[nodiscard]] std::optional<std::array<double, 2>> display_of(const Vector3& enu) const;
  /// The target whose drawn centre is nearest to display position (x, y), within `radius` pixels;
  /// the nearer to the camera wins a tie.
  [[nodiscard]] std::optional<std::size_t> pick_target(double x, double y, double radius = 10) const;

  /// Targets drawn in the selection colour with a halo (in this order; the first gets the balloon).
  void set_selection(const std::vector<std::size_t>& targets);
  /// A callout next to a target, or none.
  void set_balloon(std::optional<std::size_t> target, const std::string& text);
  /// The measurement's line between two ENU points (targets, the observer, a picked ground
  /// point), with a dot at its second end when `mark_to` (a ground point), or none.
  void set_measurement_line(std::optional<std::array<Vector3, 2>> ends, bool mark_to = false);
  /// Station `i`'s position in the scene's frame.
  [[nodiscard]] const Vector3& station_enu(std::size_t i) const { return station_enu_.at(i); }
  /// Where the ray under display position (x, y) first meets the ground: the height model's
  /// surface (core terrain_obstructions along the ray), else (without one, or off it) the grid's
  /// plane; nothing when the ray does not meet it in front of the camera.
  [[nodiscard]] std::optional<Vector3> pick_ground(double x, double y) const;

  /// Track playback: the tracks drawn up to `time` (seconds, the tracks' epoch) with a marker
  /// where each moving target is then; nothing: the whole tracks, no markers.
  void set_track_time(std::optional<double> time);
  [[nodiscard]] std::optional<double> track_time() const { return track_time_; }
  /// The distinct times of all track fixes, ascending.
  [[nodiscard]] const std::vector<double>& track_times() const { return track_times_; }

  /// Navigation. Zooms by `factor` (> 1 closer) about the world point under display position
  /// (x, y): every point on the cursor's ray stays under the cursor.
  void zoom_at(double x, double y, double factor);
  /// Moves the camera (same direction and distance) so that `enu` is at the view's centre.
  void centre_on(const Vector3& enu);
  /// Turns the camera about the focal point: azimuth about the vertical, elevation clamped
  /// between kMinElevationDeg and straight down, no roll (the view-up stays in the vertical plane).
  void orbit(double d_azimuth_deg, double d_elevation_deg);
  /// The camera's elevation (degrees, seen from the focal point), and its right and up vectors.
  [[nodiscard]] double camera_elevation() const;
  [[nodiscard]] Vector3 camera_right() const;
  [[nodiscard]] Vector3 camera_up() const;
  /// Metres per display pixel at the depth of `enu`.
  [[nodiscard]] double metres_per_pixel(const Vector3& enu) const;

  /// Text panels (the viewer's measurement, ...) that the balloon and the labels keep clear of.
  void set_panels(std::vector<vtkTextActor*> panels) { panels_ = std::move(panels); }
  /// The balloon's rectangle at the last render, or nothing when it is hidden.
  [[nodiscard]] std::optional<ScreenRect> balloon_rect() const;
  /// The rectangle of a text actor as drawn now, or nothing when it is hidden or empty.
  [[nodiscard]] std::optional<ScreenRect> text_rect(vtkTextActor* actor) const;
  /// The target and reference labels drawn at the last render, and the grid's.
  [[nodiscard]] const std::vector<DrawnLabel>& drawn_labels() const { return drawn_labels_; }
  [[nodiscard]] const std::vector<DrawnLabel>& drawn_grid_labels() const { return drawn_grid_labels_; }
  /// The rectangles the labels keep clear of at the last render: the info panel, the viewer's
  /// panels, the legend (panel_rects), and the scale bar with its text and the north arrow.
  [[nodiscard]] std::optional<ScreenRect> info_rect() const;
  [[nodiscard]] std::optional<ScreenRect> scale_bar_rect() const { return scale_rect_; }
  [[nodiscard]] std::vector<ScreenRect> legend_rects() const { return panel_rects(); }

  /// Refreshes what depends on the camera: north arrow, scale bar, balloon anchor. Called before
  /// each render by an observer on the renderer.
  void update_screen_overlays();
  /// The scale bar's current length (metres) and the info text (for tests).
  [[nodiscard]] double scale_bar_metres() const { return scale_bar_metres_; }
  /// The factor the ellipsoids are drawn enlarged by in the view now (the legend says it).
  [[nodiscard]] double ellipsoid_exaggeration() const { return exaggeration_; }
  [[nodiscard]] std::string info_text() const;
  /// How far from its station the line of sight to target `i` (as drawn) first runs below the
  /// terrain (core terrain_obstructions), or nothing when it clears it or there is no terrain.
  [[nodiscard]] std::optional<double> sight_blocked_at(std::size_t i) const;
  /// The ground's level of detail (scene_ground.cpp): each tile is drawn at the coarsest of its
  /// resolutions whose largest departure from the full grid spans at most `pixels` on the screen
  /// (0: the full grid everywhere). 0.5 unless set.
  void set_ground_tolerance(double pixels) { ground_tolerance_px_ = pixels; }
  /// The ground's triangles drawn at the last render (tiles in the view at their chosen level),
  /// and the full grid's.
  [[nodiscard]] std::size_t ground_triangles_drawn() const { return ground_drawn_; }
  [[nodiscard]] std::size_t ground_triangles_full() const { return ground_full_; }
  /// A target's CE90 disc as drawn (with the ellipsoids): on the ground under it, its radius the
  /// target's CE90 times the exaggeration.
  struct GroundDisc
  {
    std::size_t target = 0;
    Vector3 centre;
    double radius = 0; ///< metres, exaggerated
  };
  [[nodiscard]] const std::vector<GroundDisc>& ground_discs() const { return discs_; }

private:
  void build_frame_and_extent();
  void build_ground();
  void build_grid();
  void build_axes();
  void build_observers();
  void build_references();
  void build_targets();
  void build_tracks();
  void build_overlays();
  void build_legend();
  void refresh_targets(); // positions, colours, lines of sight, ellipsoids, labels
  void refresh_ellipsoids();
  void update_ground_detail(); // per frame: each ground tile's level (scene_ground.cpp)
  void refresh_discs(); // the CE90 discs under the targets, exaggerated as the ellipsoids
  /// The ground's height (ENU up) under (east, north): the height model's, a flat image's, else
  /// the grid's.
  [[nodiscard]] double ground_height_at(double east, double north) const;
  void refresh_blocked_sight(); // the stretches of the lines of sight below the terrain (scene_ground.cpp)
  /// The ellipsoids' exaggeration for the view now (pixels per metre at the focal point): the
  /// smallest of 1, 2, 5, 10, 20, 50, ... that draws the median ellipsoid's largest semi-axis at
  /// 4.5 target radii (18 px: the spheres are screen-sized, so a sphere covers at most the inner
  /// fifth of the median ellipsoid) or more. Redraws the ellipsoids and the legend when it changes.
  void update_exaggeration(double px_per_m);
  [[nodiscard]] std::string ellipsoid_legend_text() const;
  [[nodiscard]] std::string disc_legend_text() const;
  void refresh_info();
  /// Per frame: glyph scales (screen-sized), the balloon's place, the labels kept (decluttered
  /// against each other, the balloon and the panels), the grid labels in front of the camera.
  void update_glyph_scales();
  void place_balloon(double w, double h);
  void update_labels(double w, double h);
  void update_grid_labels(double w, double h);
  [[nodiscard]] std::vector<ScreenRect> panel_rects() const;
  [[nodiscard]] Colour target_colour(std::size_t i) const;
  /// A scene of several sessions (SceneData::sessions), each drawn in its own colour.
  [[nodiscard]] bool several_sessions() const { return data_.sessions.size() > 1; }
  [[nodiscard]] static Colour colour_of_session(std::size_t session);

  SceneData data_;
  SceneOptions options_;
  ImageSize size_;
  LocalFrame frame_;
  std::vector<Vector3> station_enu_;
  std::vector<Vector3> reference_enu_;
  std::vector<Vector3> target_enu_;
  std::vector<bool> target_raw_;
  std::vector<bool> selected_;
  std::vector<std::size_t> selection_;
  std::array<double, 6> bounds_{};
  double marker_ = 1;       // metres: the track playback marker's unit (the other glyphs are sized in pixels)
  double exaggeration_ = 1; // the ellipsoids' (update_exaggeration)
  double ellipsoid_axis_median_ = 0; // metres: the median largest semi-axis, unexaggerated
  int legend_ellipsoid_entry_ = -1;  // the legend's ellipsoid entry, if any
  double grid_spacing_ = 10; // metres
  double ground_ = 0;       // metres: the grid's height (up)
  double scale_bar_metres_ = 0;
  std::optional<ScreenRect> scale_rect_;  // the scale bar and its text at the last render
  std::optional<ScreenRect> north_rect_;  // the north arrow and its N
  std::optional<std::size_t> balloon_target_;
  std::optional<ScreenRect> balloon_rect_;
  std::vector<vtkTextActor*> panels_;
  struct LabelSource
  {
    Vector3 at;
    std::string text;
    int priority = 1;
    std::optional<std::size_t> target; // the target it names, if any
    double w = 0; // pixels, the text with its margin
    double h = 0;
  };
  std::vector<LabelSource> label_sources_;
  std::vector<DrawnLabel> drawn_labels_;
  std::vector<Vector3> grid_label_at_;
  std::vector<std::string> grid_label_text_;
  std::vector<DrawnLabel> drawn_grid_labels_;
  vtkSmartPointer<vtkPolyData> grid_label_poly_;
  vtkSmartPointer<vtkPolyData> observer_poly_;
  vtkSmartPointer<vtkPolyData> reference_poly_;
  bool glyphs_ = true;
  std::vector<std::vector<std::pair<double, Vector3>>> track_enu_;
  std::vector<double> track_times_;
  double track_t0_ = 0;
  double track_t1_ = 0;
  std::optional<double> track_time_;

  vtkNew<vtkRenderer> renderer_;
  vtkSmartPointer<vtkCallbackCommand> on_start_;
  /// The ground in tiles, each with its resolutions (scene_ground.cpp).
  struct GroundTile
  {
    std::array<double, 6> bounds{}; // of its surface, skirts left out
    std::vector<double> error;      // metres, per level: its largest departure from the full grid
    std::vector<std::size_t> triangles; // per level, skirts left out
    std::vector<vtkSmartPointer<vtkPolyDataMapper>> mappers; // per level
    vtkSmartPointer<vtkActor> actor;
    std::size_t level = 0;
  };
  std::vector<GroundTile> ground_tiles_;
  double ground_tolerance_px_ = 0.5;
  std::size_t ground_drawn_ = 0;
  std::size_t ground_full_ = 0;
  vtkSmartPointer<vtkActor> grid_actor_;
  vtkSmartPointer<vtkActor2D> grid_labels_;
  vtkSmartPointer<vtkAxesActor> axes_;
  vtkSmartPointer<vtkPolyData> track_poly_;
  vtkSmartPointer<vtkPolyData> track_cursor_poly_;
  vtkSmartPointer<vtkActor> track_cursor_actor_;
  vtkSmartPointer<vtkPolyData> targets_poly_;
  vtkSmartPointer<vtkActor> targets_actor_;
  vtkSmartPointer<vtkPolyData> halo_poly_;
  vtkSmartPointer<vtkActor> halo_actor_;
  vtkSmartPointer<vtkPolyData> sight_poly_;
  vtkSmartPointer<vtkActor> sight_actor_;
  vtkSmartPointer<vtkPolyData> blocked_poly_;
  vtkSmartPointer<vtkActor> blocked_actor_;
  std::vector<std::optional<double>> blocked_at_; // per target: sight_blocked_at
  bool legend_blocked_ = false; // the legend has the "below terrain" entry
  vtkSmartPointer<vtkPolyData> ellipsoid_poly_;
  vtkSmartPointer<vtkActor> ellipsoid_actor_;
  vtkSmartPointer<vtkPolyData> disc_poly_;
  vtkSmartPointer<vtkActor> disc_actor_;
  vtkSmartPointer<vtkPolyData> rim_poly_;
  vtkSmartPointer<vtkActor> rim_actor_;
  int legend_disc_entry_ = -1; // the legend's CE90 disc entry, if any
  std::vector<GroundDisc> discs_;
  vtkSmartPointer<vtkPolyData> label_poly_;
  vtkSmartPointer<vtkActor2D> label_actor_;
  vtkSmartPointer<vtkPolyData> measure_poly_;
  vtkSmartPointer<vtkActor> measure_actor_;
  vtkSmartPointer<vtkPolyData> north_poly_;
  vtkSmartPointer<vtkActor2D> north_actor_;
  vtkSmartPointer<vtkTextActor> north_text_;
  vtkSmartPointer<vtkPolyData> scale_poly_;
  vtkSmartPointer<vtkActor2D> scale_actor_;
  vtkSmartPointer<vtkTextActor> scale_text_;
  vtkSmartPointer<vtkLegendBoxActor> legend_;
  vtkSmartPointer<vtkTextActor> info_;
  vtkSmartPointer<vtkTextActor> balloon_;
};

} // namespace tnav::viz::detail
