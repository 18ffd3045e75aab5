#include <tnav/core/io/csv.hpp>

#include <tnav/core/crs.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/parse.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/time.hpp>
#include <tnav/core/validate.hpp>

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <fstream>
#include <istream>
#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <stdexcept>

namespace tnav
{
namespace
{

// The fields of one record; `where()` gives the file and line for a message, only when one is needed.
template <typename Where>
std::vector<std::string> split_record(std::string_view line, const Where& where)
{
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false;
  bool was_quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i)
  {
    const char c = line[i];
    if (quoted)
    {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
      {
        field += '"';
        ++i;
      }
      else if (c == '"')
      {
        quoted = false;
      }
      else
      {
        field += c;
      }
    }
    else if (c == '"' && trim(field).empty() && !was_quoted)
    {
      field.clear();
      quoted = true;
      was_quoted = true;
    }
    else if (c == ',')
    {
      fields.push_back(std::move(field));
      field.clear();
      was_quoted = false;
    }
    else if (c != '\r' && c != '\n')
    {
      field += c;
    }
  }
  if (quoted)
  {
    throw ParseError(fmt::format("{}: a quoted field is not closed (expected a closing '\"')", where()));
  }
  fields.push_back(std::move(field));
  return fields;
}

// A CSV file read record by record, with the header mapped to column indices.
class CsvReader
{
public:
  CsvReader(std::istream& in, std::string_view source)
    : in_(in)
    , source_(source)
  {
  }

  // Reads the header; `required` columns must be present, `optional` may be.
  void read_header(std::span<const std::string_view> required, std::span<const std::string_view> optional)
  {
    std::vector<std::string> fields;
    if (!next(fields))
    {
      throw ParseError(fmt::format("{}: the file is empty (expected a header row: {})", source_, list(required)));
    }
    for (std::size_t i = 0; i < fields.size(); ++i)
    {
      const std::string name = std::string(trim(fields[i]));
      if (!columns_.emplace(name, i).second)
      {
        throw ParseError(fmt::format("{}:{}: column '{}' appears twice in the header", source_, line_, name));
      }
    }
    for (const std::string_view name : required)
    {
      if (!columns_.contains(name))
      {
        throw ParseError(fmt::format("{}:{}: missing column '{}' (expected a header row with {}{}{})", source_,
          line_, name, list(required), optional.empty() ? "" : " and optionally ", list(optional)));
      }
    }
  }

  // The next non-blank, non-comment record; false at the end of the input.
  bool next(std::vector<std::string>& fields)
  {
    std::string text;
    while (std::getline(in_, text))
    {
      ++line_;
      if (line_ == 1 && text.starts_with("\xEF\xBB\xBF"))
      {
        text.erase(0, 3); // UTF-8 byte order mark
      }
      const std::string_view t = trim(text);
      if (t.empty() || t.front() == '#')
      {
        continue;
      }
      fields = split_record(text, [this] { return fmt::format("{}:{}", source_, line_); });
      if (!columns_.empty() && fields.size() != columns_.size())
      {
        throw ParseError(fmt::format("{}:{}: {} fields, but the header has {} columns", source_, line_,
          fields.size(), columns_.size()));
      }
      return true;
    }
    return false;
  }

  [[nodiscard]] bool has(std::string_view column) const { return columns_.contains(column); }

  // The raw text of `column` in the current record.
  [[nodiscard]] std::string_view text(const std::vector<std::string>& fields, std::string_view column) const
  {
    const auto it = columns_.find(column);
    if (it == columns_.end())
    {
      throw std::out_of_range(fmt::format("CsvReader::text: no column '{}'", column));
    }
    return trim(fields.at(it->second));
  }

  // The field's number, or a ParseError naming file, line, column and value.
  template <typename Check>
  double number(const std::vector<std::string>& fields, std::string_view column, Check&& check) const
  {
    const std::string_view value = text(fields, column);
    try
    {
      const double x = parse_number(value, column);
      check(x);
      return x;
    }
    catch (const ParseError& e)
    {
      throw ParseError(fmt::format("{}:{}: column {}", source_, line_, e.what()));
    }
  }

  // Runs the one validation of input (validate.hpp) on the record read; its error gets the file
  // and line.
  template <typename Check>
  void validated(Check&& check) const
  {
    try
    {
      check();
    }
    catch (const ParseError& e)
    {
      throw ParseError(fmt::format("{}:{}: column {}", source_, line_, e.what()));
    }
  }

  [[nodiscard]] std::string where(std::string_view column) const
  {
    return fmt::format("{}:{}: column {}", source_, line_, column);
  }
  [[nodiscard]] std::size_t line() const { return line_; }

private:
  static std::string list(std::span<const std::string_view> names)
  {
    std::string s;
    for (const std::string_view n : names)
    {
      s += (s.empty() ? "" : ", ") + std::string(n);
    }
    return s;
  }

  std::istream& in_;
  std::string source_;
  std::size_t line_ = 0;
  std::map<std::string, std::size_t, std::less<>> columns_;
};

std::ifstream open_file(const std::filesystem::path& file)
{
  std::ifstream in(file);
  if (!in)
  {
    throw Error(fmt::format("{}: cannot open the file for reading", file.string()));
  }
  return in;
}

void any(double) {}

// A row's x, y, z in `crs` (columns x, y, z, in its axis order and units, `axes` naming them in
// messages) as WGS84; `what` names the point in the message of one the CRS cannot take.
Geodetic crs_point(const CsvReader& csv, const std::vector<std::string>& f, const Crs& crs, const std::string& axes,
  const std::string& what)
{
  const auto coordinate = [&](std::string_view column) {
    try
    {
      return csv.number(f, column, any);
    }
    catch (const ParseError& e)
    {
      throw ParseError(fmt::format("{} ({})", e.what(), axes));
    }
  };
  const Vector3 xyz(coordinate("x"), coordinate("y"), coordinate("z"));
  try
  {
    return crs.to_wgs84(xyz);
  }
  catch (const Error& e)
  {
    throw ParseError(fmt::format("{}: {}: {}", csv.where("x, y, z"), what, e.what()));
  }
}

} // namespace

std::vector<std::string> split_csv_record(std::string_view line, std::string_view where)
{
  return split_record(line, [where] { return where; });
}

namespace
{

std::vector<Sighting> read_observations(std::istream& in, std::string_view source, const Crs* crs)
{
  static constexpr std::array<std::string_view, 9> required{
    "time", "kind", "name", "lat", "lon", "h", "heading", "pitch", "range"};
  static constexpr std::array<std::string_view, 9> required_xyz{
    "time", "kind", "name", "x", "y", "z", "heading", "pitch", "range"};
  static constexpr std::array<std::string_view, 3> optional{"roll", "motion", "station"};
  const std::string axes =
    crs != nullptr ? fmt::format("observer x, y, z in {}: {}", crs->label(), crs->axis_order()) : std::string();
  CsvReader csv(in, source);
  try
  {
    csv.read_header(crs != nullptr ? std::span<const std::string_view>(required_xyz) : std::span<const std::string_view>(required),
      optional);
  }
  catch (const ParseError& e)
  {
    if (crs == nullptr)
    {
      throw;
    }
    throw ParseError(fmt::format("{} ({})", e.what(), axes));
  }
  std::vector<Sighting> out;
  std::vector<std::string> f;
  while (csv.next(f))
  {
    Sighting s;
    s.line = csv.line();
    const std::string_view kind = csv.text(f, "kind");
    if (kind == "target")
    {
      s.kind = SightingKind::target;
    }
    else if (kind == "reference")
    {
      s.kind = SightingKind::reference;
    }
    else
    {
      throw ParseError(fmt::format("{}: {} is not a kind (expected target or reference)", csv.where("kind"), quoted_value(kind)));
    }
    s.name = std::string(csv.text(f, "name"));
    if (s.name.empty())
    {
      throw ParseError(fmt::format("{}: the name is empty (expected the label of the {})", csv.where("name"), kind));
    }
    try
    {
      s.observation.time = parse_time(csv.text(f, "time"), "time");
    }
    catch (const ParseError& e)
    {
      throw ParseError(fmt::format("{}:{}: column {}", source, csv.line(), e.what()));
    }
    Observation& o = s.observation;
    if (crs != nullptr)
    {
      o.observer = crs_point(csv, f, *crs, axes, fmt::format("the observer of {}", quoted_value(s.name)));
    }
    else
    {
      o.observer.lat =
        csv.number(f, "lat", [](double x) { check_range(x, -90, 90, true, "lat", "degrees in [-90, 90]"); });
      o.observer.lon =
        csv.number(f, "lon", [](double x) { check_range(x, -180, 360, false, "lon", "degrees in [-180, 360)"); });
      o.observer.h = csv.number(f, "h", any);
    }
    o.attitude.heading = csv.number(f, "heading", any);
    o.attitude.pitch =
      csv.number(f, "pitch", [](double x) { check_range(x, -90, 90, true, "pitch", "degrees in [-90, 90]"); });
    if (csv.has("roll") && !csv.text(f, "roll").empty())
    {
      o.attitude.roll = csv.number(f, "roll", any);
    }
    o.range = csv.number(f, "range", [](double x) { check_positive(x, "range", "a distance in metres > 0"); });
    if (csv.has("motion") && !csv.text(f, "motion").empty())
    {
      const std::string_view motion = csv.text(f, "motion");
      s.motion = parse_motion(motion);
      if (!s.motion || s.kind != SightingKind::target)
      {
        throw ParseError(fmt::format("{}: '{}' is not a motion (expected static, moving or empty{})",
          csv.where("motion"), motion.substr(0, 40), s.kind == SightingKind::target ? "" : "; a reference point does not move"));
      }
    }
    if (csv.has("station"))
    {
      s.station = std::string(csv.text(f, "station"));
    }
    csv.validated([&] { validate_sighting(s); });
    out.push_back(std::move(s));
  }
  return out;
}

} // namespace

std::vector<Sighting> read_observations_csv(std::istream& in, std::string_view source)
{
  return read_observations(in, source, nullptr);
}

std::vector<Sighting> read_observations_csv(std::istream& in, std::string_view source, const Crs& observer_crs)
{
  return read_observations(in, source, &observer_crs);
}

std::vector<Sighting> read_observations_csv(const std::filesystem::path& file)
{
  std::ifstream in = open_file(file);
  return read_observations_csv(in, file.string());
}

std::vector<Sighting> read_observations_csv(const std::filesystem::path& file, const Crs& observer_crs)
{
  std::ifstream in = open_file(file);
  return read_observations_csv(in, file.string(), observer_crs);
}

namespace
{

// A reference point's name from its row: not empty, and not one of `names` (which it joins).
std::string reference_name(const CsvReader& csv, const std::vector<std::string>& f, std::set<std::string>& names)
{
  std::string name(csv.text(f, "name"));
  if (name.empty())
  {
    throw ParseError(fmt::format("{}: the name is empty (expected the reference point's label)", csv.where("name")));
  }
  if (!names.insert(name).second)
  {
    throw ParseError(fmt::format("{}: reference point {} is listed twice (expected unique names)", csv.where("name"),
      quoted_value(name)));
  }
  return name;
}

} // namespace

std::vector<ReferencePoint> read_references_csv(std::istream& in, std::string_view source)
{
  static constexpr std::array<std::string_view, 4> required{"name", "lat", "lon", "h"};
  static constexpr std::array<std::string_view, 1> optional{"sigma"};
  CsvReader csv(in, source);
  csv.read_header(required, optional);
  std::vector<ReferencePoint> out;
  std::set<std::string> names;
  std::vector<std::string> f;
  while (csv.next(f))
  {
    ReferencePoint r;
    r.name = reference_name(csv, f, names);
    r.position.lat =
      csv.number(f, "lat", [](double x) { check_range(x, -90, 90, true, "lat", "degrees in [-90, 90]"); });
    r.position.lon =
      csv.number(f, "lon", [](double x) { check_range(x, -180, 360, false, "lon", "degrees in [-180, 360)"); });
    r.position.h = csv.number(f, "h", any);
    if (csv.has("sigma") && !csv.text(f, "sigma").empty())
    {
      r.sigma = csv.number(f, "sigma", [](double x) { check_positive(x, "sigma", "metres > 0"); });
    }
    csv.validated([&] { validate_reference(r); });
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<ReferencePoint> read_references_csv(const std::filesystem::path& file)
{
  std::ifstream in = open_file(file);
  return read_references_csv(in, file.string());
}

std::vector<ReferencePoint> read_references_csv(std::istream& in, std::string_view source, const Crs& crs)
{
  static constexpr std::array<std::string_view, 4> required{"name", "x", "y", "z"};
  static constexpr std::array<std::string_view, 1> optional{"sigma"};
  const std::string axes = fmt::format("x, y, z in {}: {}", crs.label(), crs.axis_order());
  CsvReader csv(in, source);
  try
  {
    csv.read_header(required, optional);
  }
  catch (const ParseError& e)
  {
    throw ParseError(fmt::format("{} ({})", e.what(), axes));
  }
  std::vector<ReferencePoint> out;
  std::set<std::string> names;
  std::vector<std::string> f;
  while (csv.next(f))
  {
    ReferencePoint r;
    r.name = reference_name(csv, f, names);
    r.position = crs_point(csv, f, crs, axes, fmt::format("reference point {}", quoted_value(r.name)));
    if (csv.has("sigma") && !csv.text(f, "sigma").empty())
    {
      r.sigma = csv.number(f, "sigma", [](double x) { check_positive(x, "sigma", "metres > 0"); });
    }
    csv.validated([&] { validate_reference(r); });
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<ReferencePoint> read_references_csv(const std::filesystem::path& file, const Crs& crs)
{
  std::ifstream in = open_file(file);
  return read_references_csv(in, file.string(), crs);
}

void write_observations_csv(std::ostream& out, std::span<const Sighting> sightings)
{
  const auto field = [](const std::string& text) {
    if (text.find_first_of(",\"\r\n") == std::string::npos && !text.starts_with('#'))
    {
      return text;
    }
    std::string quoted = "\"";
    for (const char c : text)
    {
      quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    }
    return quoted + "\"";
  };
  out << "time,kind,name,lat,lon,h,heading,pitch,roll,range\n";
  for (const Sighting& s : sightings)
  {
    const Observation& o = s.observation;
    // ISO 8601 within years 1 to 9999; plain seconds outside (a file's own epoch may be anything).
    const bool iso = o.time >= -62135596800.0 && o.time < 253402300800.0;
    out << fmt::format("{},{},{},{:.9f},{:.9f},{:.4f},{:.6f},{:.6f},{:.6f},{:.4f}\n",
      iso ? format_time_iso8601(o.time) : fmt::format("{:.6f}", o.time),
      to_string(s.kind), field(s.name), o.observer.lat, o.observer.lon, o.observer.h, o.attitude.heading,
      o.attitude.pitch, o.attitude.roll, o.range);
  }
}

} // namespace tnav
