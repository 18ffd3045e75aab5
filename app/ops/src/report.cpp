#include <tnav/ops/report.hpp>

#include "svg_plot.hpp"

#include <tnav/ops/calibration_report.hpp>
#include <tnav/ops/crs_output.hpp>
#include <tnav/ops/ground.hpp>
#include <tnav/ops/output.hpp>
#include <tnav/ops/project_io.hpp>
#include <tnav/ops/scene_source.hpp>
#include <tnav/ops/sensor_options.hpp>
#include <tnav/ops/write_file.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geoid.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/grid.hpp>
#include <tnav/core/terrain.hpp>
#include <tnav/core/time.hpp>
#include <tnav/viz/render.hpp>

#include <fmt/format.h>
#include <openssl/evp.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include <unistd.h>

namespace tnav::ops
{

namespace fs = std::filesystem;

void define_report(CLI::App& cmd, ReportOptions& o)
{
  cmd.description("Write a survey report of a session: one self-contained HTML file (set-up, sensor model, "
                  "calibration and its residuals, targets with grid coordinates and heights above the geoid, "
                  "tracks, snapshots and plots) that prints to PDF from a browser");
  add_project_arguments(cmd, o.file, o.session, Front::subcommand);
  cmd.add_option("-o,--out", o.out, "The HTML file to write")->type_name("OUT.html")->required();
  cmd.add_flag("!--no-pictures", o.pictures,
    "Leave the snapshots out (no off-screen rendering needed); the tables and plots stay");
  cmd.add_option("--size", o.size, "The snapshots' size in pixels")->type_name("WxH")->capture_default_str();
}

std::string file_sha256(const std::string& file)
{
  std::ifstream in(file, std::ios::binary);
  if (!in)
  {
    throw Error(fmt::format("{}: cannot be read for its checksum: {}", file, std::strerror(errno)));
  }
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), &EVP_MD_CTX_free);
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1)
  {
    throw Error("SHA-256 is not available from OpenSSL");
  }
  std::vector<char> buffer(1 << 16);
  while (in)
  {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    if (in.gcount() > 0)
    {
      EVP_DigestUpdate(ctx.get(), buffer.data(), static_cast<std::size_t>(in.gcount()));
    }
  }
  if (in.bad())
  {
    throw Error(fmt::format("{}: reading it for its checksum failed", file));
  }
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  EVP_DigestFinal_ex(ctx.get(), digest, &length);
  std::string hex;
  for (unsigned int i = 0; i < length; ++i)
  {
    hex += fmt::format("{:02x}", digest[i]);
  }
  return hex;
}

namespace
{

std::string base64(const std::string& bytes)
{
  std::string out(4 * ((bytes.size() + 2) / 3) + 1, '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()),
    reinterpret_cast<const unsigned char*>(bytes.data()), static_cast<int>(bytes.size()));
  out.resize(static_cast<std::size_t>(n));
  return out;
}

std::string read_bytes(const fs::path& file)
{
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A table cell holding a number: shown rounded, its full value in data-value (the report's numbers
// can be read back exactly, as the tests do).
std::string number_cell(const std::string& key, double value, int digits)
{
  if (!std::isfinite(value))
  {
    return fmt::format("<td data-key=\"{}\" class=\"num\">-</td>", key);
  }
  return fmt::format("<td data-key=\"{}\" data-value=\"{:.17g}\" class=\"num\">{:.{}f}</td>", key, value, value, digits);
}

std::string text_cell(const std::string& key, const std::string& text)
{
  return fmt::format("<td data-key=\"{}\">{}</td>", key, html_escape(text));
}

double number_or_nan(const nlohmann::ordered_json& j, const char* key)
{
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::nan("");
}

constexpr const char* kStyle = R"(
:root { font-family: "DejaVu Sans", "Liberation Sans", Arial, sans-serif; color: #111; }
body { max-width: 1100px; margin: 24px auto; padding: 0 16px; font-size: 14px; line-height: 1.4; }
h1 { font-size: 24px; margin-bottom: 4px; }
h2 { font-size: 18px; border-bottom: 2px solid #345; padding-bottom: 2px; margin-top: 28px; }
h3 { font-size: 15px; margin-bottom: 4px; }
table { border-collapse: collapse; margin: 8px 0 12px; }
th, td { border: 1px solid #bbb; padding: 3px 7px; text-align: left; vertical-align: top; }
th { background: #e8edf2; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
table.facts th { width: 16em; }
table.wide { font-size: 12.5px; }
table.wide td, table.wide th { padding: 2px 5px; }
.meta { color: #444; font-size: 12px; }
.verdict-ok { color: #176117; font-weight: bold; }
.verdict-bad { color: #a11; font-weight: bold; }
.note { color: #444; font-style: italic; }
figure { margin: 12px 0; }
figure img { max-width: 100%; border: 1px solid #999; }
figcaption { font-size: 12px; color: #333; }
svg.plot { max-width: 100%; height: auto; border: 1px solid #ccc; }
@page { size: A4; margin: 14mm; }
@media print {
  body { max-width: none; margin: 0; padding: 0; font-size: 10.5pt; }
  h2 { break-after: avoid; page-break-after: avoid; }
  table { font-size: 9pt; }
  table.wide { font-size: 7.5pt; }
  thead { display: table-header-group; }
  tr, figure, svg { break-inside: avoid; page-break-inside: avoid; }
  a { color: inherit; text-decoration: none; }
}
)";

struct ReportContext
{
  const storage::Project& project;
  const storage::SessionInfo& session;
  std::vector<storage::TargetRow> rows;
  std::vector<storage::NamedTarget> targets;
  GridReference origin_grid;
  /// The project's CRS (with_project_crs): the targets' coordinates are in it; none: in the
  /// origin's UTM zone.
  const CrsOutput& crs;
};

// The grid the targets' coordinates are given in, for the set-up and the targets' note.
std::string grid_text(const ReportContext& c)
{
  if (c.crs.crs() != nullptr)
  {
    return fmt::format("{} ({}), the project's CRS; axes {}", c.crs.crs()->name(), c.crs.crs()->code(),
      c.crs.crs()->axis_order());
  }
  return fmt::format("UTM zone {} (the zone of the origin, for every point of the session)", c.origin_grid.zone_name());
}

std::string facts_row(const std::string& what, const std::string& value)
{
  return fmt::format("<tr><th>{}</th><td>{}</td></tr>\n", html_escape(what), html_escape(value));
}

std::string setup_section(const ReportContext& c, const viz::SceneData& scene)
{
  const storage::SessionInfo& s = c.session;
  double first = std::numeric_limits<double>::infinity();
  double last = -first;
  for (const Sighting& o : c.project.observations(s.name))
  {
    first = std::min(first, o.observation.time);
    last = std::max(last, o.observation.time);
  }
  std::string html = "<section id=\"setup\">\n<h2>Set-up</h2>\n<table class=\"facts\">\n";
  html += facts_row("session", s.name);
  html += facts_row("created", s.created);
  if (std::isfinite(first))
  {
    html += facts_row("observed", fmt::format("{} to {} ({:.0f} s)", format_time_iso8601(first),
                                    format_time_iso8601(last), last - first));
  }
  html += facts_row("observations", fmt::format("{} (target shots and reference sightings)", s.observations));
  html += facts_row("named targets", fmt::format("{} from {} shots", c.targets.size(), c.rows.size()));
  html += facts_row("reference points", fmt::format("{}", s.references));
  html += facts_row("frame origin (first observer position)",
    fmt::format("{:.9f} N, {:.9f} E, h {:.3f} m (WGS84 ellipsoid)", s.origin.lat, s.origin.lon, s.origin.h));
  html += facts_row("grid", fmt::format("{}; WGS84 (EPSG:4979) for latitude, longitude and ellipsoidal height",
                              grid_text(c)));
  html += "</table>\n";
  html += "<h3>Stations (observer set-ups)</h3>\n<table id=\"stations-table\">\n<thead><tr><th>station</th><th>lat "
          "(deg)</th><th>lon (deg)</th><th>h (m)</th><th>first heading (deg)</th></tr></thead>\n<tbody>\n";
  for (std::size_t i = 0; i < scene.observers.size(); ++i)
  {
    const viz::ObserverStation& o = scene.observers[i];
    html += fmt::format("<tr>{}{}{}{}{}</tr>\n", text_cell("station", fmt::format("{}", i + 1)),
      number_cell("lat", o.position.lat, 7), number_cell("lon", o.position.lon, 7), number_cell("h", o.position.h, 2),
      number_cell("heading", o.heading, 2));
  }
  html += "</tbody></table>\n";
  const auto source_row = [](const char* what, const ErrorSource& e, const char* unit, int digits) {
    return fmt::format("<tr><th>{}</th><td class=\"num\">{:.{}f} {}</td><td class=\"num\">{:.{}f} {}</td></tr>\n", what,
      e.bias, digits, unit, e.sigma, digits, unit);
  };
  const auto model_table = [&](const SensorModel& m, const std::string& title, const std::string& id) {
    std::string t = fmt::format("<h3>{}</h3>\n<table id=\"{}\">\n<thead><tr><th>error (1-sigma)</th><th>systematic "
                                "(per set-up)</th><th>random (per shot)</th></tr></thead>\n<tbody>\n",
      html_escape(title), id);
    t += source_row("observer east", m.east, "m", 3);
    t += source_row("observer north", m.north, "m", 3);
    t += source_row("observer up", m.up, "m", 3);
    t += source_row("heading", m.heading, "deg", 4);
    t += source_row("pitch", m.pitch, "deg", 4);
    t += source_row("range, constant", m.range.constant, "m", 3);
    ErrorSource ppm{m.range.proportional.bias * 1e6, m.range.proportional.sigma * 1e6};
    t += source_row("range, proportional", ppm, "ppm", 0);
    return t + "</tbody></table>\n";
  };
  html += model_table(s.sensor_model, "Sensor model as imported", "sensor-model");
  if (s.calibrated_model)
  {
    html += model_table(*s.calibrated_model, "Sensor model after the calibration (the targets' figures use it)",
      "calibrated-sensor-model");
  }
  return html + "</section>\n";
}

std::string calibration_section(const ReportContext& c, std::vector<std::string>& plots)
{
  std::string html = "<section id=\"calibration\">\n<h2>Calibration</h2>\n";
  const std::optional<storage::StoredCalibration> cal = c.project.active_calibration(c.session.name);
  if (!cal)
  {
    return html + "<p class=\"note\">The session is not calibrated: its targets are positioned from the raw "
                  "observations (tnav calibrate estimates the unit's heading and pitch bias against reference "
                  "points).</p>\n</section>\n";
  }
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(cal->report_json, nullptr, false);
  if (j.is_discarded())
  {
    j = nlohmann::ordered_json::object();
  }
  const nlohmann::ordered_json sigma = j.value("sigma", nlohmann::ordered_json::object());
  const auto with_sigma = [&](double value, const char* key, const char* unit, int digits) {
    const std::string s = sigma.contains(key) && sigma[key].is_number()
                            ? fmt::format(" &plusmn; {:.{}f}", sigma[key].get<double>(), digits)
                            : std::string(" (not estimated)");
    return fmt::format("<td class=\"num\" data-key=\"{}\" data-value=\"{:.17g}\">{:.{}f}{} {}</td>", key, value, value,
      digits, s, unit);
  };
  const Calibration& k = cal->calibration;
  html += fmt::format("<p>Method <b>{}</b>, stored {} (calibration {}). Biases are measured minus true: the "
                      "corrected value is the measured one less the bias; the range scale is measured / true.</p>\n",
    html_escape(cal->method), html_escape(cal->created), cal->id);
  html += "<table id=\"calibration-table\" class=\"facts\">\n<tbody>\n";
  html += "<tr><th>heading bias</th>" + with_sigma(k.heading_bias, "heading_bias_deg", "deg", 5) + "</tr>\n";
  html += "<tr><th>pitch bias</th>" + with_sigma(k.pitch_bias, "pitch_bias_deg", "deg", 5) + "</tr>\n";
  html += "<tr><th>range scale</th>" + with_sigma(k.range_scale, "range_scale", "", 6) + "</tr>\n";
  html += "<tr><th>observer offset east</th>" + with_sigma(k.observer_offset_enu.x(), "offset_east_m", "m", 3) + "</tr>\n";
  html += "<tr><th>observer offset north</th>" + with_sigma(k.observer_offset_enu.y(), "offset_north_m", "m", 3) + "</tr>\n";
  html += "<tr><th>observer offset up</th>" + with_sigma(k.observer_offset_enu.z(), "offset_up_m", "m", 3) + "</tr>\n";
  for (const StationCalibration& st : k.stations)
  {
    // A station's own height offset (self-calibration with offset-up), beside the common one.
    const std::string key = fmt::format("offset_up_m_station_{}", st.station);
    if (sigma.contains(key))
    {
      html += fmt::format("<tr><th>station {} own height offset</th>", st.station) +
              with_sigma(st.observer_offset_enu.z() - k.observer_offset_enu.z(), key.c_str(), "m", 3) + "</tr>\n";
    }
  }
  html += fmt::format("<tr><th>residual RMS</th><td class=\"num\" data-key=\"residual_rms_m\" "
                      "data-value=\"{:.17g}\">{:.3f} m</td></tr>\n",
    cal->residual_rms_m, cal->residual_rms_m);
  const int dof = j.value("degrees_of_freedom", 0);
  if (dof > 0)
  {
    html += fmt::format("<tr><th>global test (99 %)</th><td>chi-square {:.2f} with {} degrees of freedom, limit "
                        "{:.2f}; variance factor {}</td></tr>\n",
      number_or_nan(j, "chi_square"), dof, number_or_nan(j, "chi_square_limit_99"),
      j.contains("variance_factor") && j["variance_factor"].is_number()
        ? fmt::format("{:.3f}", j["variance_factor"].get<double>())
        : std::string("-"));
  }
  const std::string verdict = j.value("verdict", std::string());
  const bool passed = verdict.rfind("ok", 0) == 0; // core's verdicts begin "ok" when the test passes
  html += fmt::format("<tr><th>verdict</th><td id=\"calibration-verdict\" class=\"{}\">{}</td></tr>\n",
    passed ? "verdict-ok" : "verdict-bad", html_escape(verdict.empty() ? "-" : verdict));
  html += "</tbody></table>\n";
  const nlohmann::ordered_json residuals = j.value("residuals", nlohmann::ordered_json::array());
  if (!residuals.empty())
  {
    html += "<h3>Residuals per reference sighting</h3>\n<table id=\"residuals-table\" class=\"wide\">\n<thead><tr><th>#</th>"
            "<th>reference point</th><th>line</th><th>heading (deg)</th><th>pitch (deg)</th><th>range (m)</th>"
            "<th>position (m)</th><th>w (Baarda)</th><th>flag</th></tr></thead>\n<tbody>\n";
    SvgSeries bars{"|position residual| (m)", {}, {}, {}};
    std::size_t n = 0;
    for (const auto& r : residuals)
    {
      ++n;
      double position = std::nan("");
      if (r.contains("position_enu_m") && r["position_enu_m"].is_array() && r["position_enu_m"].size() == 3)
      {
        const auto& p = r["position_enu_m"];
        position = std::hypot(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
      }
      const bool blunder = r.value("blunder", false);
      html += fmt::format("<tr>{}{}{}{}{}{}{}{}{}</tr>\n", text_cell("index", fmt::format("{}", n)),
        text_cell("name", r.value("name", std::string())), text_cell("line", fmt::format("{}", r.value("line", 0))),
        number_cell("heading_deg", number_or_nan(r, "heading_deg"), 5), number_cell("pitch_deg", number_or_nan(r, "pitch_deg"), 5),
        number_cell("range_m", number_or_nan(r, "range_m"), 3), number_cell("position_m", position, 3),
        number_cell("w", number_or_nan(r, "w"), 2), text_cell("flag", blunder ? "blunder" : ""));
      bars.x.push_back(static_cast<double>(n));
      bars.y.push_back(position);
      bars.labels.push_back(fmt::format("{} (line {}): {:.3f} m", r.value("name", std::string()), r.value("line", 0), position));
    }
    html += "</tbody></table>\n";
    SvgPlot plot;
    plot.title = "Residuals per reference sighting";
    plot.x_title = "sighting (# of the table)";
    plot.y_title = "position residual (m)";
    plot.mark = SvgMark::bars;
    plot.series.push_back(std::move(bars));
    plots.push_back(svg_plot(plot, "plot-residuals"));
  }
  return html + "</section>\n";
}

std::string targets_section(const ReportContext& c, std::vector<std::string>& plots)
{
  const Geoid& geoid = c.crs.geoid();
  const Crs* crs = c.crs.crs();
  std::string html = "<section id=\"targets\">\n<h2>Targets</h2>\n";
  html += fmt::format("<p>One row per named target: a static one at the position adjusted from all its shots, a "
                      "moving one at its latest smoothed fix. Grid: {}; heights above the WGS84 ellipsoid "
                      "(h) and above the geoid ({}: H = h - N). CE90 and LE90 are the horizontal radius and vertical "
                      "half-interval holding the target with 90 % probability.</p>\n",
    html_escape(grid_text(c)), html_escape(geoid.name()));
  html += "<table id=\"targets-table\" class=\"wide\">\n<thead><tr><th>name</th><th>motion</th><th>shots</th><th>lat (deg)</th>"
          "<th>lon (deg)</th><th>h (m)</th><th>H geoid (m)</th>";
  if (crs != nullptr)
  {
    for (const CrsAxis& a : crs->axes())
    {
      html += fmt::format("<th>{} ({})</th>", html_escape(a.abbreviation), html_escape(a.unit));
    }
  }
  else
  {
    html += fmt::format("<th>E {0} (m)</th><th>N {0} (m)</th>", c.origin_grid.zone_name());
  }
  html += "<th>CE90 (m)</th><th>LE90 (m)</th><th>calibrated</th><th>last shot (UTC)</th></tr></thead>\n<tbody>\n";
  SvgSeries statics{"static", {}, {}, {}};
  SvgSeries movers{"moving (latest fix)", {}, {}, {}};
  for (const storage::NamedTarget& t : c.targets)
  {
    const nlohmann::ordered_json j = named_target_json(t); // the same object targets --json prints
    const double lat = j["lat"].get<double>();
    const double lon = j["lon"].get<double>();
    const double h = j["h"].get<double>();
    const double separation = geoid.separation(lat, lon);
    std::string grid_cells;
    if (crs != nullptr)
    {
      const Vector3 xyz = crs->from_wgs84({lat, lon, h});
      const char* keys[3] = {"crs_x", "crs_y", "crs_z"};
      for (std::size_t i = 0; i < crs->axes().size() && i < 3; ++i)
      {
        const bool angle = crs->axes()[i].unit.find("degree") != std::string::npos;
        grid_cells += number_cell(keys[i], xyz[static_cast<Eigen::Index>(i)], angle ? 9 : 3);
      }
    }
    else
    {
      const GridReference g = grid_reference({lat, lon, h}, c.origin_grid.zone, c.origin_grid.north);
      grid_cells = number_cell("easting", g.easting, 3) + number_cell("northing", g.northing, 3);
    }
    const std::string shots =
      t.estimate.used == t.estimate.shots ? fmt::format("{}", t.estimate.shots)
                                          : fmt::format("{} of {}", t.estimate.used, t.estimate.shots);
    html += fmt::format("<tr data-name=\"{}\">{}{}{}{}{}{}{}{}{}{}{}{}</tr>\n", html_escape(t.name),
      text_cell("name", t.name), text_cell("motion", j["motion"].get<std::string>()), text_cell("shots", shots),
      number_cell("lat", lat, 8), number_cell("lon", lon, 8), number_cell("h", h, 3),
      number_cell("geoid_height", h - separation, 3), grid_cells, number_cell("ce90", number_or_nan(j, "ce90"), 3),
      number_cell("le90", number_or_nan(j, "le90"), 3), text_cell("calibrated", t.calibrated ? "yes" : "no"),
      text_cell("last_time", j["last_time"].get<std::string>()));
    double range = 0;
    for (const std::size_t r : t.rows)
    {
      range += c.rows[r].observation.range;
    }
    range /= static_cast<double>(std::max<std::size_t>(1, t.rows.size()));
    SvgSeries& s = t.estimate.motion == Motion::moving ? movers : statics;
    s.x.push_back(range);
    s.y.push_back(number_or_nan(j, "ce90"));
    s.labels.push_back(fmt::format("{}: CE90 {:.3f} m at {:.0f} m", t.name, number_or_nan(j, "ce90"), range));
  }
  html += "</tbody></table>\n";
  if (c.targets.empty())
  {
    html += "<p class=\"note\">The session has no target shots.</p>\n";
  }
  SvgPlot plot;
  plot.title = "Uncertainty against range";
  plot.x_title = "laser range (m, mean of the target's shots)";
  plot.y_title = "CE90 (m)";
  plot.mark = SvgMark::points;
  if (!statics.x.empty())
  {
    plot.series.push_back(std::move(statics));
  }
  if (!movers.x.empty())
  {
    plot.series.push_back(std::move(movers));
  }
  plots.insert(plots.begin(), svg_plot(plot, "plot-error-range"));
  return html + "</section>\n";
}

std::string tracks_section(const ReportContext& c, std::vector<std::string>& plots, std::size_t& count)
{
  const std::vector<NamedTrack> tracks = session_tracks(c.rows, c.session);
  count = tracks.size();
  std::string html = "<section id=\"tracks\">\n<h2>Tracks</h2>\n";
  if (tracks.empty())
  {
    return html + "<p class=\"note\">No moving target in this session.</p>\n</section>\n";
  }
  html += "<p>Each moving target's shots through the tracking filter and smoother; speeds are the smoothed "
          "ones.</p>\n<table id=\"tracks-table\" class=\"wide\">\n<thead><tr><th>name</th><th>start (UTC)</th><th>end (UTC)</th>"
          "<th>duration (s)</th><th>shots</th><th>gated</th><th>mean speed (m/s)</th><th>max speed (m/s)</th>"
          "</tr></thead>\n<tbody>\n";
  for (const NamedTrack& t : tracks)
  {
    const std::vector<TrackEpoch>& e = t.track.smoothed;
    if (e.empty())
    {
      continue;
    }
    double sum = 0;
    double top = 0;
    SvgPlot plot;
    plot.title = fmt::format("Speed of {}", t.name);
    plot.x_title = "time since the first shot (s)";
    plot.y_title = "smoothed speed (m/s)";
    plot.mark = SvgMark::line;
    SvgSeries s{t.name, {}, {}, {}};
    for (const TrackEpoch& k : e)
    {
      sum += k.speed();
      top = std::max(top, k.speed());
      s.x.push_back(k.time - e.front().time);
      s.y.push_back(k.speed());
    }
    plot.series.push_back(std::move(s));
    plots.push_back(svg_plot(plot, "plot-speed-" + t.name));
    html += fmt::format("<tr data-name=\"{}\">{}{}{}{}{}{}{}{}</tr>\n", html_escape(t.name), text_cell("name", t.name),
      text_cell("start", format_time_iso8601(e.front().time)), text_cell("end", format_time_iso8601(e.back().time)),
      number_cell("duration", e.back().time - e.front().time, 1),
      text_cell("shots", fmt::format("{}", e.size())), text_cell("gated", fmt::format("{}", t.track.gated)),
      number_cell("mean_speed", sum / static_cast<double>(e.size()), 2), number_cell("max_speed", top, 2));
  }
  return html + "</tbody></table>\n</section>\n";
}

// Under a height model: the targets whose line of sight runs below it (core terrain_obstructions,
// as the scene draws them), with where it first goes under.
std::string terrain_note(const viz::SceneData& scene)
{
  if (!scene.ground || !scene.ground->heights)
  {
    return "";
  }
  const LocalFrame frame(scene.frame_origin());
  std::string blocked;
  for (const viz::SceneTarget& t : scene.targets)
  {
    if (t.station >= scene.observers.size())
    {
      continue;
    }
    const std::vector<Obstruction> below = terrain_obstructions(
      *scene.ground->heights, frame.enu(scene.observers[t.station].position), frame.enu(t.position));
    if (!below.empty())
    {
      blocked += fmt::format("{}<span class=\"blocked\" data-name=\"{}\" data-value=\"{:.17g}\">{} (line of sight blocked "
                             "by terrain at {:.0f} m)</span>",
        blocked.empty() ? "" : ", ", html_escape(t.name), below.front().from, html_escape(t.name), below.front().from);
    }
  }
  return fmt::format("<p id=\"terrain-note\">Ground: {}. {}</p>\n", html_escape(scene.ground->description),
    blocked.empty() ? std::string("Every line of sight clears the terrain.")
                    : "Lines of sight below the terrain (drawn dashed red): " + blocked + ".");
}

std::string pictures_section(const LoadedScene& loaded, const ReportOptions& o, std::size_t& count)
{
  std::string html = "<section id=\"pictures\">\n<h2>Scene</h2>\n";
  if (!o.pictures)
  {
    return html + "<p class=\"note\">Snapshots left out (--no-pictures).</p>\n</section>\n";
  }
  viz::ImageSize size;
  try
  {
    size = viz::parse_image_size(o.size, "--size");
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
  const fs::path dir = fs::temp_directory_path() / fmt::format("tnav-report-{}", ::getpid());
  fs::create_directories(dir);
  struct Cleanup
  {
    fs::path dir;
    ~Cleanup()
    {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{dir};
  html += terrain_note(loaded.scene);
  for (const viz::ViewPreset view : {viz::ViewPreset::top, viz::ViewPreset::iso})
  {
    viz::SnapshotOptions options;
    options.size = size;
    options.scene.view = view;
    options.scene.ellipsoids = true;
    const fs::path png = dir / fmt::format("{}.png", viz::to_string(view));
    try
    {
      (void)viz::write_snapshot(loaded.scene, options, png);
    }
    catch (const viz::RenderError& e)
    {
      throw viz::RenderError(fmt::format("{} (tnav report --no-pictures writes the report without its snapshots)", e.what()));
    }
    const std::string caption = view == viz::ViewPreset::top
                                  ? "From above, north up: stations, reference points, targets, lines of sight and tracks."
                                  : "From the south-west and above.";
    html += fmt::format("<figure id=\"snapshot-{}\"><img alt=\"snapshot, {} view\" width=\"{}\" height=\"{}\" "
                        "src=\"data:image/png;base64,{}\"><figcaption>{}</figcaption></figure>\n",
      viz::to_string(view), viz::to_string(view), size.width, size.height, base64(read_bytes(png)), caption);
    ++count;
  }
  return html + "</section>\n";
}

} // namespace

std::string report_html(const storage::Project& project, const storage::SessionInfo& session,
  const ReportOptions& options, const std::string& project_checksum, ReportSummary& summary)
{
  const SessionGrid grid = session_grid(session.origin); // the one zone of the session, as every door shows it
  const CrsOutput crs(with_project_crs({}, project));
  ReportContext c{project, session, project.targets(session.name, false), {},
    grid_reference(session.origin, grid.zone, grid.north), crs};
  c.targets = storage::name_targets(c.rows);
  LoadedScene loaded = scene_of_session(project, session, false, true);
  if (options.pictures)
  {
    // The terrain and imagery the project remembers, under its snapshots.
    add_ground(loaded.scene, project_ground_request(project, {}));
  }
  std::vector<std::string> plots;
  std::string body;
  body += setup_section(c, loaded.scene);
  body += calibration_section(c, plots);
  body += targets_section(c, plots);
  body += tracks_section(c, plots, summary.tracks);
  body += pictures_section(loaded, options, summary.pictures);
  body += "<section id=\"plots\">\n<h2>Plots</h2>\n";
  for (const std::string& p : plots)
  {
    body += "<figure>" + p + "</figure>\n";
  }
  body += "</section>\n";
  summary.targets = c.targets.size();
  summary.plots = plots.size();
  const std::string title = fmt::format("Survey report: {}, session {}", project.file().filename().string(), session.name);
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"generator\" content=\"tnav " + options.version + "\">\n";
  html += "<title>" + html_escape(title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n";
  html += "<header>\n<h1>" + html_escape(title) + "</h1>\n";
  html += fmt::format("<p class=\"meta\">Made by <span id=\"tnav-version\">tnav {}</span> on {} from "
                      "<span id=\"project-file\">{}</span>, SHA-256 <code id=\"project-sha256\">{}</code>.</p>\n",
    options.version, format_time_iso8601(static_cast<double>(std::time(nullptr))), html_escape(project.file().string()),
    project_checksum);
  html += "</header>\n<main>\n" + body + "</main>\n";
  html += fmt::format("<footer class=\"meta\"><p>tnav {}; project file SHA-256 {}.</p></footer>\n</body>\n</html>\n",
    options.version, project_checksum);
  return html;
}

void run_report(const ReportOptions& o)
{
  const std::string checksum = file_sha256(o.file);
  const storage::Project project = open_project(o.file, false);
  const storage::SessionInfo session = choose_session(project, o.session);
  const KeptFile keep[] = {{o.file, "the project file"}};
  check_output(o.out, keep);
  ReportSummary summary;
  const std::string html = report_html(project, session, o, checksum, summary);
  write_file(o.out, [&](PendingFile& f) { f.stream() << html; }, keep);
  std::cout << fmt::format("report of session '{}': {} target{}, {} track{}, {} snapshot{}, {} plot{} -> {}\n",
    session.name, summary.targets, summary.targets == 1 ? "" : "s", summary.tracks, summary.tracks == 1 ? "" : "s",
    summary.pictures, summary.pictures == 1 ? "" : "s", summary.plots, summary.plots == 1 ? "" : "s", o.out);
}

} // namespace tnav::ops
