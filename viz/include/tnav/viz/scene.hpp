#pragma once
/// @file
/// What the 3D view shows, as plain core values: the app fills a SceneData from a CSV of
/// observations or from a project file, and the viz library draws it in the local East-North-Up
/// frame at the session's origin. No VTK here.

#include <tnav/core/terrain.hpp>
#include <tnav/core/types.hpp>
#include <tnav/core/uncertainty.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace tnav::viz
{

/// How a target's position came about; the colour of its sphere and legend entry.
enum class TargetState
{
  raw,        ///< computed from the measured attitude and range
  calibrated, ///< computed after the calibration's corrections
  selected,   ///< picked by the user (drawn on top, in the selection colour)
};

/// One place the observer stood, with the heading its boresight pointed along.
struct ObserverStation
{
  Geodetic position;
  double heading = 0; ///< degrees clockwise from true north
  std::size_t session = 0; ///< index into SceneData::sessions (a scene of several sessions)
};

/// A point whose position is known (a surveyed reference point).
struct ScenePoint
{
  std::string name;
  Geodetic position;
  std::size_t session = 0; ///< index into SceneData::sessions (a scene of several sessions)
};

/// One target.
struct SceneTarget
{
  std::string name;
  Geodetic position;                    ///< the position shown (calibrated when `state` is calibrated)
  std::optional<Geodetic> raw_position; ///< the uncalibrated position, when one is known and differs
  TargetState state = TargetState::raw;
  /// The 3x3 covariance of the position in ENU (square metres); no ellipsoid without it.
  std::optional<Covariance3> covariance_enu;
  /// Index into SceneData::observers of the station it was shot from: its line of sight starts
  /// there. Out of range: no line of sight.
  std::size_t station = 0;
  std::size_t session = 0; ///< index into SceneData::sessions (a scene of several sessions)
};

/// One fix of a moving target.
struct TrackPoint
{
  double time = 0; ///< seconds, any epoch
  Geodetic position;
};

/// The path of a moving target, drawn as a polyline coloured by time.
struct SceneTrack
{
  std::string name;
  std::vector<TrackPoint> points; ///< in time order
  std::size_t session = 0; ///< index into SceneData::sessions (a scene of several sessions)
};

/// One of the sessions of a scene that shows several (`tnav view A.gpkg B.gpkg`): each is drawn in
/// its own colour (session_colour) and has its own legend entry, "NAME (FILE)".
struct SceneSession
{
  std::string name;
  std::string file;        ///< the file it was read from, as given
  std::string calibration; ///< its line of the info overlay (SceneData::calibration of one session)
};

/// The colour of session `i` of a scene of several: a fixed palette of six, distinguishable on the
/// dark background and from the selection's red and the reference points' yellow (components in
/// [0, 1]); the seventh session takes the first's colour again.
[[nodiscard]] std::array<double, 3> session_colour(std::size_t i);

/// The ground under the survey (`--terrain`, `--imagery`): a regular grid of surface points in the
/// scene's ENU frame, and optionally an image draped over it. The app reads the rasters (GDAL) and
/// puts the points in the frame (heights above the ellipsoid, the earth's curvature included); viz
/// only draws them.
struct SceneGround
{
  int columns = 0; ///< grid points west to east
  int rows = 0;    ///< grid points south to north
  /// columns * rows points, row-major from the south-west corner: [row * columns + column]. A point
  /// with a NaN coordinate has no ground (outside the height model or its no-data): the cells around
  /// it are left out.
  std::vector<Vector3> enu;
  /// Texture coordinates of each point in the image, (0, 0) its south-west corner, (1, 1) the
  /// north-east one; same order as `enu`. Empty when there is no image.
  std::vector<std::array<float, 2>> texture;
  int image_width = 0;
  int image_height = 0;
  /// RGB, 3 bytes a pixel, row 0 the southern one; image_width * image_height * 3 bytes.
  std::vector<std::uint8_t> rgb;
  /// The heights come from a height model (else the ground is flat, under an image).
  bool terrain = false;
  /// With a height model: its heights (up, ENU metres) on the grid's regular layout in the scene's
  /// frame, which the lines of sight are tested against (core terrain_obstructions).
  std::optional<HeightGrid> heights;
  /// What it was made of, e.g. "terrain dem.tif (EGM96 heights), imagery ortho.tif".
  std::string description;
};

/// Everything one view of a session shows.
struct SceneData
{
  std::string session;
  /// The ENU frame's origin. When absent: the first observer station, else the first target, else
  /// the first reference point, else (0, 0, 0).
  std::optional<Geodetic> origin;
  /// One line in the info overlay, e.g. "uncalibrated" or "heading -0.21 deg, pitch 0.08 deg".
  std::string calibration = "uncalibrated";
  std::vector<ObserverStation> observers;
  std::vector<ScenePoint> references;
  std::vector<SceneTarget> targets;
  std::vector<SceneTrack> tracks;
  /// The session's targets when the scene holds only some of them (more than `targets.size()`:
  /// a large session thinned to what can be drawn; the info panel says so), else 0.
  std::size_t targets_in_session = 0;
  /// The ground surface (terrain and/or imagery), when one was asked for.
  std::optional<SceneGround> ground;
  /// How they were thinned, for the info panel (e.g. "all within 100 m of a station, every 20th beyond").
  std::string thinned;
  /// Two or more: the scene shows several sessions, in one frame (`origin`, the first's); every
  /// observer, reference point, target and track says whose it is (its `session`), and each
  /// session's are drawn in its own colour. Empty (or one): one session, as `session` names it.
  std::vector<SceneSession> sessions;

  /// The origin of the ENU frame the scene is drawn in (see `origin`).
  [[nodiscard]] Geodetic frame_origin() const;
};

/// Camera presets.
enum class ViewPreset
{
  top,      ///< looking straight down, north up
  iso,      ///< from the south-west and above
  side,     ///< from the south, nearly horizontal
  observer, ///< from the first observer station, along its heading
};

/// `top`, `iso`, `side` or `observer`; throws tnav::ParseError naming `field` otherwise.
[[nodiscard]] ViewPreset parse_view_preset(std::string_view text, std::string_view field);
[[nodiscard]] std::string_view to_string(ViewPreset view);

/// Which ellipsoid is drawn from a covariance.
enum class EllipsoidScale
{
  one_sigma, ///< semi-axes are the standard deviations along the principal axes
  p90,       ///< the ellipsoid holding 90 % of a 3D Gaussian error (2.5003 sigma)
};

/// What is drawn; every flag is a toggle key in the viewer.
struct SceneOptions
{
  ViewPreset view = ViewPreset::iso;
  bool labels = true;
  bool ellipsoids = false;
  EllipsoidScale ellipsoid_scale = EllipsoidScale::p90;
  bool lines_of_sight = true;
  bool grid = true;
  bool raw = false; ///< draw the raw positions of calibrated targets instead of the calibrated ones
  bool legend = true;
  bool info = true;
};

/// Above this many targets they are drawn as points (vertices) rather than sphere glyphs, and
/// labels, lines of sight and ellipsoids are drawn for the selected targets only: sphere glyphs
/// cost 4.5 s a frame at 1e5 in software rendering, vertices 0.1 s.
inline constexpr std::size_t kGlyphTargetLimit = 2000;

/// Above this many targets only the selected targets are labelled (reference points always are):
/// placing and drawing a thousand labels costs more than a second a frame in software rendering.
inline constexpr std::size_t kLabelTargetLimit = 250;

} // namespace tnav::viz
