#include <tnav/storage/export.hpp>

#include <tnav/core/crs.hpp>
#include <tnav/core/geoid.hpp>
#include <tnav/core/sighting.hpp>
#include <tnav/core/time.hpp>
#include <tnav/core/validate.hpp>

#include <tnav/core/error.hpp>

#include <fmt/format.h>
#include <minizip/zip.h>
#include <openssl/sha.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <map>
#include <ostream>
#include <set>
#include <string>
#include <tuple>

namespace tnav::storage
{
namespace
{

std::string json_string(std::string_view s)
{
  std::string out = "\"";
  for (const char c : valid_utf8(s))
  {
    switch (c)
    {
    case '"': out += "\\\""; break;
    case '\\': out += "\\\\"; break;
    case '\n': out += "\\n"; break;
    case '\r': out += "\\r"; break;
    case '\t': out += "\\t"; break;
    default:
      if (static_cast<unsigned char>(c) < 0x20)
      {
        out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
      }
      else
      {
        out += c;
      }
    }
  }
  return out + "\"";
}

std::string xml_text(std::string_view s)
{
  std::string out;
  for (const char c : valid_utf8(s))
  {
    switch (c)
    {
    case '<': out += "&lt;"; break;
    case '>': out += "&gt;"; break;
    case '&': out += "&amp;"; break;
    case '"': out += "&quot;"; break;
    case '\'': out += "&apos;"; break;
    default:
      // XML 1.0 forbids control characters other than tab, newline and carriage return.
      if (static_cast<unsigned char>(c) >= 0x20 || c == '\t' || c == '\n' || c == '\r')
      {
        out += c;
      }
    }
  }
  return out;
}

std::string csv_field(std::string_view text, CsvCells cells = CsvCells::neutralised)
{
  std::string s(text);
  // What a spreadsheet would take for a formula is shown as text (CsvCells).
  if (cells == CsvCells::neutralised && !s.empty() && std::string_view("=+-@\t\r").find(s.front()) != std::string_view::npos)
  {
    s.insert(0, 1, '\'');
  }
  if (s.find_first_of(",\"\r\n") == std::string::npos)
  {
    return s;
  }
  std::string out = "\"";
  for (const char c : s)
  {
    out += c == '"' ? std::string("\"\"") : std::string(1, c);
  }
  return out + "\"";
}

// Shortest round-trip digits (fmt's default for double).
std::string number(double v)
{
  return fmt::format("{}", v);
}

std::string optional_number(const std::optional<double>& v, std::string_view none)
{
  return v ? number(*v) : std::string(none);
}

// Longitude in [-180, 180] (RFC 7946 section 4).
double normal_lon(double lon)
{
  if (lon >= -180.0 && lon <= 180.0)
  {
    return lon; // as stored, to the last bit
  }
  double l = std::fmod(lon + 180.0, 360.0);
  if (l < 0)
  {
    l += 360.0;
  }
  return l - 180.0;
}

// A number, or `none` when it is not finite.
std::string finite_or(double v, std::string_view none)
{
  return std::isfinite(v) ? number(v) : std::string(none);
}

std::string csv_line(const TargetRow& t, CsvCells cells)
{
  return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}", csv_field(t.name, cells), csv_field(t.session, cells),
    format_time_iso8601(t.time), number(t.position.lat), number(t.position.lon), number(t.position.h),
    number(t.enu.x()), number(t.enu.y()), number(t.enu.z()), optional_number(t.ce90, ""), optional_number(t.le90, ""),
    optional_number(t.sep, ""), t.calibrated ? "true" : "false",
    t.calibration_id ? std::to_string(*t.calibration_id) : std::string());
}

constexpr std::string_view kCsvHeader = "name,session,time,lat,lon,h,e,n,u,ce90,le90,sep,calibrated,calibration_id";

// The tracks of one session, in the order given, each once: a session's targets come in more than
// one run (and Folder) when another session was imported between them.
std::vector<const TrackRow*> tracks_of_session(std::span<const TrackRow> tracks, const std::string& session,
  std::set<std::string>& done)
{
  std::vector<const TrackRow*> out;
  if (!done.insert(session).second)
  {
    return out;
  }
  for (const TrackRow& t : tracks)
  {
    if (t.session == session && t.epochs.size() >= 2)
    {
      out.push_back(&t);
    }
  }
  return out;
}

// The height above the geoid of KML's altitudes.
double geoid_height(const Geodetic& g, const ExportPositions& positions)
{
  const Geoid& geoid = positions.geoid != nullptr ? *positions.geoid : Geoid::egm96();
  return g.h - geoid.separation(g.lat, g.lon);
}

void write_kml_tracks(std::ostream& out, const std::vector<const TrackRow*>& tracks, const ExportPositions& positions)
{
  if (tracks.empty())
  {
    return;
  }
  out << "<Folder><name>tracks</name>\n";
  for (const TrackRow* t : tracks)
  {
    out << "<Placemark><name>" << xml_text(t->name) << "</name><description>track of " << xml_text(t->name) << ", "
        << t->epochs.size() << " epochs" << (t->calibrated ? ", calibrated" : "") << "</description>"
        << "<gx:Track><altitudeMode>absolute</altitudeMode>";
    for (const TrackEpochRow& e : t->epochs)
    {
      out << "<when>" << format_time_iso8601(e.time) << "</when>";
    }
    for (const TrackEpochRow& e : t->epochs)
    {
      out << "<gx:coord>" << number(normal_lon(e.position.lon)) << ' ' << number(e.position.lat) << ' '
          << number(geoid_height(e.position, positions)) << "</gx:coord>";
    }
    out << "<ExtendedData><SchemaData schemaUrl=\"#tnav_track\">";
    const auto array = [&](std::string_view name, auto value) {
      out << "<gx:SimpleArrayData name=\"" << name << "\">";
      for (const TrackEpochRow& e : t->epochs)
      {
        out << "<gx:value>" << value(e) << "</gx:value>";
      }
      out << "</gx:SimpleArrayData>";
    };
    array("h", [](const TrackEpochRow& e) { return number(e.position.h); });
    array("speed", [](const TrackEpochRow& e) { return finite_or(e.speed, ""); });
    array("course", [](const TrackEpochRow& e) { return finite_or(e.course, ""); });
    array("gated", [](const TrackEpochRow& e) { return std::string(e.gated ? "true" : "false"); });
    out << "</SchemaData></ExtendedData></gx:Track></Placemark>\n";
  }
  out << "</Folder>\n";
}

} // namespace

const Crs* ExportPositions::crs_of(std::string_view session) const
{
  if (crs != nullptr)
  {
    return crs;
  }
  const auto it = session_crs.find(session);
  return it == session_crs.end() ? nullptr : it->second;
}

std::optional<ExportFormat> export_format(std::string_view name)
{
  if (name == "csv")
  {
    return ExportFormat::csv;
  }
  if (name == "geojson")
  {
    return ExportFormat::geojson;
  }
  if (name == "kml")
  {
    return ExportFormat::kml;
  }
  if (name == "cot")
  {
    return ExportFormat::cot;
  }
  return std::nullopt;
}

void write_csv(std::ostream& out, std::span<const TargetRow> targets, CsvCells cells)
{
  out << kCsvHeader << '\n';
  for (const TargetRow& t : targets)
  {
    out << csv_line(t, cells) << '\n';
  }
}

void write_csv(std::ostream& out, std::span<const TargetRow> targets, std::span<const TrackRow> tracks, CsvCells cells,
  const ExportPositions& positions)
{
  const bool with_crs = positions.crs != nullptr || !positions.session_crs.empty();
  const auto crs_cells = [&](const TargetRow& t) {
    if (!with_crs)
    {
      return std::string();
    }
    const Crs* crs = positions.crs_of(t.session);
    if (crs == nullptr)
    {
      return std::string(",,,,");
    }
    const Vector3 xyz = crs->from_wgs84(t.position);
    return fmt::format(",{},{},{},{}", number(xyz.x()), number(xyz.y()), number(xyz.z()), csv_field(crs->code()));
  };
  std::map<std::tuple<std::string, std::string, double>, std::pair<const TrackRow*, const TrackEpochRow*>> epochs;
  for (const TrackRow& t : tracks)
  {
    for (const TrackEpochRow& e : t.epochs)
    {
      epochs.emplace(std::tuple(t.session, t.name, e.time), std::pair(&t, &e));
    }
  }
  out << kCsvHeader << ",track,track_lat,track_lon,track_h,speed,speed_sigma,course,course_sigma,gated"
      << (with_crs ? ",x,y,z,crs" : "") << '\n';
  for (const TargetRow& t : targets)
  {
    out << csv_line(t, cells);
    const auto it = epochs.find(std::tuple(t.session, t.name, t.observation.time));
    if (it == epochs.end())
    {
      out << ",,,,,,,,," << crs_cells(t) << '\n';
      continue;
    }
    const TrackEpochRow& e = *it->second.second;
    out << fmt::format(",{},{},{},{},{},{},{},{},{}{}\n", csv_field(it->second.first->name, cells), number(e.position.lat),
      number(e.position.lon), number(e.position.h), finite_or(e.speed, ""), finite_or(e.speed_sigma, ""),
      finite_or(e.course, ""), finite_or(e.course_sigma, ""), e.gated ? "true" : "false", crs_cells(t));
  }
}

void write_geojson(std::ostream& out, std::span<const TargetRow> targets)
{
  write_geojson(out, targets, {});
}

void write_geojson(
  std::ostream& out, std::span<const TargetRow> targets, std::span<const TrackRow> tracks, const ExportPositions& positions)
{
  const Geoid& geoid = positions.geoid != nullptr ? *positions.geoid : Geoid::egm96();
  const std::string geoid_name = json_string(geoid.name());
  out << "{\"type\":\"FeatureCollection\",\"features\":[";
  bool first = true;
  for (const TargetRow& t : targets)
  {
    out << (first ? "\n" : ",\n");
    first = false;
    const double separation = geoid.separation(t.position.lat, t.position.lon);
    out << fmt::format(
      "{{\"type\":\"Feature\",\"id\":{},\"geometry\":{{\"type\":\"Point\",\"coordinates\":[{},{},{}]}},"
      "\"properties\":{{\"name\":{},\"session\":{},\"time\":{},\"lat\":{},\"lon\":{},\"h\":{},"
      "\"H\":{},\"geoid_separation\":{},\"geoid\":{},"
      "\"e\":{},\"n\":{},\"u\":{},\"ce90\":{},\"le90\":{},\"sep\":{},\"calibrated\":{},\"calibration_id\":{}}}}}",
      t.fid, number(normal_lon(t.position.lon)), number(t.position.lat), number(t.position.h), json_string(t.name),
      json_string(t.session), json_string(format_time_iso8601(t.time)), number(t.position.lat),
      number(t.position.lon), number(t.position.h), number(t.position.h - separation), number(separation), geoid_name,
      number(t.enu.x()), number(t.enu.y()), number(t.enu.z()),
      optional_number(t.ce90, "null"), optional_number(t.le90, "null"), optional_number(t.sep, "null"),
      t.calibrated ? "true" : "false", t.calibration_id ? std::to_string(*t.calibration_id) : std::string("null"));
  }
  for (const TrackRow& t : tracks)
  {
    if (t.epochs.size() < 2)
    {
      continue; // a LineString needs two positions (RFC 7946 section 3.1.4)
    }
    out << (first ? "\n" : ",\n");
    first = false;
    std::string coordinates;
    std::string times;
    std::string speed;
    std::string speed_sigma;
    std::string course;
    std::string course_sigma;
    std::string gated;
    for (const TrackEpochRow& e : t.epochs)
    {
      const bool more = !coordinates.empty();
      const std::string comma = more ? "," : "";
      coordinates += fmt::format("{}[{},{},{}]", comma, number(normal_lon(e.position.lon)), number(e.position.lat),
        number(e.position.h));
      times += comma + json_string(format_time_iso8601(e.time));
      speed += comma + finite_or(e.speed, "null");
      speed_sigma += comma + finite_or(e.speed_sigma, "null");
      course += comma + finite_or(e.course, "null");
      course_sigma += comma + finite_or(e.course_sigma, "null");
      gated += comma + (e.gated ? "true" : "false");
    }
    out << fmt::format("{{\"type\":\"Feature\",\"id\":{},\"geometry\":{{\"type\":\"LineString\",\"coordinates\":[{}]}},"
                       "\"properties\":{{\"kind\":\"track\",\"name\":{},\"session\":{},\"calibrated\":{},\"start\":{},"
                       "\"end\":{},\"times\":[{}],\"speed\":[{}],\"speed_sigma\":[{}],\"course\":[{}],"
                       "\"course_sigma\":[{}],\"gated\":[{}]}}}}",
      json_string(fmt::format("track:{}:{}", t.session, t.name)), coordinates, json_string(t.name),
      json_string(t.session), t.calibrated ? "true" : "false", json_string(format_time_iso8601(t.epochs.front().time)),
      json_string(format_time_iso8601(t.epochs.back().time)), times, speed, speed_sigma, course, course_sigma, gated);
  }
  out << "\n]}\n";
}

void write_kml(std::ostream& out, std::span<const TargetRow> targets)
{
  write_kml(out, targets, {});
}

void write_kml(
  std::ostream& out, std::span<const TargetRow> targets, std::span<const TrackRow> tracks, const ExportPositions& positions)
{
  const bool any_track = std::any_of(tracks.begin(), tracks.end(), [](const TrackRow& t) { return t.epochs.size() >= 2; });
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\""
      << (any_track ? " xmlns:gx=\"http://www.google.com/kml/ext/2.2\"" : "") << ">\n<Document>\n<name>tnav targets</name>\n";
  if (any_track)
  {
    out << "<Schema id=\"tnav_track\" name=\"tnav_track\">"
           "<gx:SimpleArrayField name=\"h\" type=\"double\"><displayName>ellipsoidal height (m)</displayName>"
           "</gx:SimpleArrayField><gx:SimpleArrayField name=\"speed\" type=\"double\"><displayName>speed (m/s)"
           "</displayName></gx:SimpleArrayField><gx:SimpleArrayField name=\"course\" type=\"double\"><displayName>"
           "course (deg)</displayName></gx:SimpleArrayField><gx:SimpleArrayField name=\"gated\" type=\"bool\">"
           "<displayName>gated</displayName></gx:SimpleArrayField></Schema>\n";
  }
  std::string session;
  bool open = false;
  std::set<std::string> done;
  for (const TargetRow& t : targets)
  {
    if (!open || t.session != session)
    {
      if (open)
      {
        write_kml_tracks(out, tracks_of_session(tracks, session, done), positions);
        out << "</Folder>\n";
      }
      session = t.session;
      open = true;
      out << "<Folder><name>" << xml_text(session) << "</name>\n";
    }
    out << "<Placemark><name>" << xml_text(t.name) << "</name>"
        << "<TimeStamp><when>" << format_time_iso8601(t.time) << "</when></TimeStamp><ExtendedData>";
    const auto data = [&](std::string_view key, const std::string& value) {
      out << "<Data name=\"" << key << "\"><value>" << xml_text(value) << "</value></Data>";
    };
    data("lat", number(t.position.lat));
    data("lon", number(t.position.lon));
    const double height = geoid_height(t.position, positions);
    data("h", number(t.position.h));
    data("H", number(height));
    data("ce90", optional_number(t.ce90, ""));
    data("le90", optional_number(t.le90, ""));
    data("calibrated", t.calibrated ? "true" : "false");
    out << "</ExtendedData><Point><altitudeMode>absolute</altitudeMode><coordinates>"
        << number(normal_lon(t.position.lon)) << ',' << number(t.position.lat) << ',' << number(height)
        << "</coordinates></Point>"
        << "</Placemark>\n";
  }
  if (open)
  {
    write_kml_tracks(out, tracks_of_session(tracks, session, done), positions);
    out << "</Folder>\n";
  }
  out << "</Document>\n</kml>\n";
}

namespace
{

// A number as xs:decimal takes it: plain notation (no exponent), the shortest digits that read back
// as the same double.
std::string decimal(double v)
{
  std::array<char, 512> buffer{};
  const auto [end, error] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), v, std::chars_format::fixed);
  if (error != std::errc())
  {
    throw Error(fmt::format("Cursor-on-Target: {} has no decimal form (expected a finite number)", v));
  }
  return std::string(buffer.data(), end);
}

std::string utc_time(double t)
{
  return format_time_iso8601(t);
}

const TrackEpochRow* latest_epoch(std::span<const TrackRow> tracks, const TargetRow& t)
{
  for (const TrackRow& track : tracks)
  {
    if (track.name == t.name && track.session == t.session && !track.epochs.empty())
    {
      return &track.epochs.back();
    }
  }
  return nullptr;
}

std::string cot_document(const TargetRow& t, const TrackEpochRow* epoch, const std::string& uid, const Geoid& geoid)
{
  const double separation = geoid.separation(t.position.lat, t.position.lon);
  const double height = t.position.h - separation;
  // CoT's value for an unknown circular or linear error.
  constexpr double unknown = 9999999.0;
  const double ce = t.ce90 && std::isfinite(*t.ce90) ? *t.ce90 : unknown;
  const double le = t.le90 && std::isfinite(*t.le90) ? *t.le90 : unknown;
  std::string track;
  if (epoch != nullptr && std::isfinite(epoch->course) && std::isfinite(epoch->speed))
  {
    double course = std::fmod(epoch->course, 360.0);
    course = course < 0 ? course + 360.0 : course;
    track = fmt::format("<track course=\"{}\" speed=\"{}\"/>", decimal(course), decimal(epoch->speed));
  }
  const std::string remarks = fmt::format(
    "tnav target {}, session {}{}: ce is the CE90 and le the LE90 in metres (90 % horizontal radius, 90 % "
    "vertical half-interval; 9999999 = unknown); hae is the height above the WGS84 ellipsoid; the point is "
    "computed from a GNSS/INS fix and a laser range (how m-l); height above the geoid {} m ({}, separation {} m){}",
    t.name, t.session, t.calibrated ? ", calibrated" : "", fmt::format("{:.3f}", height), geoid.name(),
    fmt::format("{:.3f}", separation), track.empty() ? "" : "; track: course and speed of its latest fix");
  const std::string time = utc_time(t.time);
  return fmt::format("<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"yes\"?>\n"
                     "<event version=\"2.0\" uid=\"{}\" type=\"a-u-G\" how=\"m-l\" time=\"{}\" start=\"{}\" stale=\"{}\">"
                     "<point lat=\"{}\" lon=\"{}\" hae=\"{}\" ce=\"{}\" le=\"{}\"/><detail><contact callsign=\"{}\"/>"
                     "<precisionlocation geopointsrc=\"CALC\" altsrc=\"CALC\"/>{}<tnav geoid=\"{}\" geoid_separation=\"{}\" "
                     "height_above_geoid=\"{}\"/><remarks>{}</remarks></detail></event>\n",
    xml_text(uid), time, time, utc_time(t.time + 86400.0), decimal(t.position.lat), decimal(normal_lon(t.position.lon)),
    decimal(t.position.h), decimal(ce), decimal(le), xml_text(t.name), track, xml_text(geoid.name()), decimal(separation),
    decimal(height), xml_text(remarks));
}

} // namespace

std::string cot_uid(std::string_view project, std::string_view name)
{
  // RFC 4122 section 4.3: SHA-1 of the namespace's 16 bytes and the name; the URL namespace.
  constexpr std::array<unsigned char, 16> url_namespace = {
    0x6b, 0xa7, 0xb8, 0x11, 0x9d, 0xad, 0x11, 0xd1, 0x80, 0xb4, 0x00, 0xc0, 0x4f, 0xd4, 0x30, 0xc8};
  const std::string text = fmt::format("tnav:{}/{}", project, name);
  std::string input(url_namespace.begin(), url_namespace.end());
  input += text;
  std::array<unsigned char, SHA_DIGEST_LENGTH> digest{};
  SHA1(reinterpret_cast<const unsigned char*>(input.data()), input.size(), digest.data());
  digest[6] = static_cast<unsigned char>((digest[6] & 0x0F) | 0x50);
  digest[8] = static_cast<unsigned char>((digest[8] & 0x3F) | 0x80);
  std::string out;
  for (std::size_t i = 0; i < 16; ++i)
  {
    out += fmt::format("{:02x}", digest[i]);
    if (i == 3 || i == 5 || i == 7 || i == 9)
    {
      out += '-';
    }
  }
  return out;
}

std::string cot_project_key(std::string_view title, const std::filesystem::path& file)
{
  return title.empty() ? file.stem().string() : std::string(title);
}

std::vector<CotEvent> cot_events(
  std::span<const TargetRow> targets, std::span<const TrackRow> tracks, std::string_view project, const Geoid* geoid)
{
  const Geoid& model = geoid != nullptr ? *geoid : Geoid::egm96();
  // One per name: the latest fix of a name shot in several sessions (the later row on a tie).
  std::map<std::string, std::size_t> latest;
  std::vector<const TargetRow*> order;
  for (const TargetRow& t : targets)
  {
    const auto [it, added] = latest.try_emplace(t.name, order.size());
    if (added)
    {
      order.push_back(&t);
    }
    else if (t.time >= order[it->second]->time)
    {
      order[it->second] = &t;
    }
  }
  std::vector<CotEvent> out;
  out.reserve(order.size());
  for (const TargetRow* t : order)
  {
    std::string uid = cot_uid(project, t->name);
    std::string xml = cot_document(*t, latest_epoch(tracks, *t), uid, model);
    out.push_back({std::move(uid), t->name, std::move(xml)});
  }
  return out;
}

std::string cot_manifest(std::span<const CotEvent> events, std::string_view project)
{
  std::string out = fmt::format("<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"yes\"?>\n"
                                "<MissionPackageManifest version=\"2\">\n<Configuration>\n"
                                "<Parameter name=\"uid\" value=\"{}\"/>\n<Parameter name=\"name\" value=\"{}\"/>\n"
                                "</Configuration>\n<Contents>\n",
    cot_uid(project, ""), xml_text(fmt::format("tnav {}", project)));
  for (const CotEvent& e : events)
  {
    out += fmt::format("<Content ignore=\"false\" zipEntry=\"{0}/{0}.cot\"><Parameter name=\"uid\" value=\"{0}\"/></Content>\n",
      xml_text(e.uid));
  }
  return out + "</Contents>\n</MissionPackageManifest>\n";
}

void write_cot_package(const std::filesystem::path& file, std::span<const CotEvent> events, std::string_view project)
{
  const auto fail = [&](std::string_view what) {
    return Error(fmt::format("{}: writing the data package failed: {} (expected a writable file)", file.string(), what));
  };
  zipFile zip = zipOpen64(file.c_str(), APPEND_STATUS_CREATE);
  if (zip == nullptr)
  {
    throw fail("minizip could not create the zip");
  }
  // A fixed date on every entry (1980-01-01, the zip format's first), so that the same targets
  // export to the same bytes.
  zip_fileinfo info{};
  info.tmz_date.tm_year = 1980;
  info.tmz_date.tm_mday = 1;
  const auto entry = [&](const std::string& name, const std::string& data) {
    if (zipOpenNewFileInZip64(zip, name.c_str(), &info, nullptr, 0, nullptr, 0, nullptr, Z_DEFLATED,
          Z_DEFAULT_COMPRESSION, 0) != ZIP_OK ||
        zipWriteInFileInZip(zip, data.data(), static_cast<unsigned>(data.size())) != ZIP_OK ||
        zipCloseFileInZip(zip) != ZIP_OK)
    {
      zipClose(zip, nullptr);
      throw fail(fmt::format("entry {}", name));
    }
  };
  entry("MANIFEST/manifest.xml", cot_manifest(events, project));
  for (const CotEvent& e : events)
  {
    entry(fmt::format("{0}/{0}.cot", e.uid), e.xml);
  }
  if (zipClose(zip, nullptr) != ZIP_OK)
  {
    throw fail("closing the zip");
  }
}

void write(std::ostream& out, ExportFormat format, std::span<const TargetRow> targets,
  std::span<const TrackRow> tracks, CsvCells cells, const ExportPositions& positions)
{
  switch (format)
  {
  case ExportFormat::csv: write_csv(out, targets, tracks, cells, positions); break;
  case ExportFormat::geojson: write_geojson(out, targets, tracks, positions); break;
  case ExportFormat::kml: write_kml(out, targets, tracks, positions); break;
  case ExportFormat::cot: throw Error("Cursor-on-Target is written as events (cot_events), not as one stream");
  }
}

void write(std::ostream& out, ExportFormat format, std::span<const TargetRow> targets, CsvCells cells)
{
  switch (format)
  {
  case ExportFormat::csv: write_csv(out, targets, cells); break;
  case ExportFormat::geojson: write_geojson(out, targets); break;
  case ExportFormat::kml: write_kml(out, targets); break;
  case ExportFormat::cot: throw Error("Cursor-on-Target is written as events (cot_events), not as one stream");
  }
}

} // namespace tnav::storage
