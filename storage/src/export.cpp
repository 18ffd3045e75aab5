#include <tnav/storage/export.hpp>

#include <tnav/core/csv.hpp>

#include <fmt/format.h>

#include <ostream>
#include <cmath>
#include <string>

namespace tnav::storage
{
namespace
{

std::string json_string(std::string_view s)
{
  std::string out = "\"";
  for (const char c : s)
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
  for (const char c : s)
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

std::string csv_field(std::string_view s)
{
  if (s.find_first_of(",\"\r\n") == std::string_view::npos)
  {
    return std::string(s);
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

} // namespace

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

void write_csv(std::ostream& out, std::span<const TargetRow> targets)
{
  out << "name,session,time,lat,lon,h,e,n,u,ce90,le90,sep,calibrated,calibration_id\n";
  for (const TargetRow& t : targets)
  {
    out << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", csv_field(t.name), csv_field(t.session),
      format_time_iso8601(t.time), number(t.position.lat), number(t.position.lon), number(t.position.h),
      number(t.enu.x()), number(t.enu.y()), number(t.enu.z()), optional_number(t.ce90, ""),
      optional_number(t.le90, ""), optional_number(t.sep, ""), t.calibrated ? "true" : "false",
      t.calibration_id ? std::to_string(*t.calibration_id) : std::string());
  }
}

void write_geojson(std::ostream& out, std::span<const TargetRow> targets)
{
  out << "{\"type\":\"FeatureCollection\",\"features\":[";
  bool first = true;
  for (const TargetRow& t : targets)
  {
    out << (first ? "\n" : ",\n");
    first = false;
    out << fmt::format(
      "{{\"type\":\"Feature\",\"id\":{},\"geometry\":{{\"type\":\"Point\",\"coordinates\":[{},{},{}]}},"
      "\"properties\":{{\"name\":{},\"session\":{},\"time\":{},\"lat\":{},\"lon\":{},\"h\":{},"
      "\"e\":{},\"n\":{},\"u\":{},\"ce90\":{},\"le90\":{},\"sep\":{},\"calibrated\":{},\"calibration_id\":{}}}}}",
      t.fid, number(normal_lon(t.position.lon)), number(t.position.lat), number(t.position.h), json_string(t.name),
      json_string(t.session), json_string(format_time_iso8601(t.time)), number(t.position.lat),
      number(t.position.lon), number(t.position.h), number(t.enu.x()), number(t.enu.y()), number(t.enu.z()),
      optional_number(t.ce90, "null"), optional_number(t.le90, "null"), optional_number(t.sep, "null"),
      t.calibrated ? "true" : "false", t.calibration_id ? std::to_string(*t.calibration_id) : std::string("null"));
  }
  out << "\n]}\n";
}

void write_kml(std::ostream& out, std::span<const TargetRow> targets)
{
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n<name>tnav targets</name>\n";
  std::string session;
  bool open = false;
  for (const TargetRow& t : targets)
  {
    if (!open || t.session != session)
    {
      if (open)
      {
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
    data("h", number(t.position.h));
    data("ce90", optional_number(t.ce90, ""));
    data("le90", optional_number(t.le90, ""));
    data("calibrated", t.calibrated ? "true" : "false");
    out << "</ExtendedData><Point><altitudeMode>clampToGround</altitudeMode><coordinates>"
        << number(normal_lon(t.position.lon)) << ',' << number(t.position.lat) << ",0</coordinates></Point>"
        << "</Placemark>\n";
  }
  if (open)
  {
    out << "</Folder>\n";
  }
  out << "</Document>\n</kml>\n";
}

void write_cot(std::ostream& out, std::span<const TargetRow> targets)
{
  // CoT's value for an unknown circular or linear error.
  constexpr std::string_view unknown = "9999999.0";
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"yes\"?>\n<events>\n";
  for (const TargetRow& t : targets)
  {
    const std::string time = format_time_iso8601(t.time);
    const std::string stale = format_time_iso8601(t.time + 86400.0);
    out << fmt::format("<event version=\"2.0\" uid=\"{}\" type=\"a-u-G\" how=\"h-e\" time=\"{}\" start=\"{}\" "
                       "stale=\"{}\"><point lat=\"{}\" lon=\"{}\" hae=\"{}\" ce=\"{}\" le=\"{}\"/>"
                       "<detail><contact callsign=\"{}\"/><remarks>{}</remarks></detail></event>\n",
      xml_text(fmt::format("tnav.{}.{}", t.session, t.fid)), time, time, stale, number(t.position.lat),
      number(normal_lon(t.position.lon)), number(t.position.h), optional_number(t.ce90, unknown),
      optional_number(t.le90, unknown), xml_text(t.name),
      xml_text(fmt::format("session {}{}", t.session, t.calibrated ? ", calibrated" : "")));
  }
  out << "</events>\n";
}

void write(std::ostream& out, ExportFormat format, std::span<const TargetRow> targets)
{
  switch (format)
  {
  case ExportFormat::csv: write_csv(out, targets); break;
  case ExportFormat::geojson: write_geojson(out, targets); break;
  case ExportFormat::kml: write_kml(out, targets); break;
  case ExportFormat::cot: write_cot(out, targets); break;
  }
}

} // namespace tnav::storage
