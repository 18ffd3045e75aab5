#include <tnav/ops/measure.hpp>

#include <tnav/ops/measure_report.hpp>
#include <tnav/ops/output.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/inverse.hpp>
#include <tnav/core/pairs.hpp>
#include <tnav/core/uncertainty.hpp>

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <iterator>
#include <span>
#include <vector>

namespace tnav::ops
{

void define_measure(CLI::App& cmd, MeasureOptions& o, Front front)
{
  cmd.description("Slant range, horizontal range, height difference, azimuth and elevation between two targets");
  add_project_arguments(cmd, o.file, o.session, front);
  cmd.add_option("A", o.a, "Name of the first target (its estimate: adjusted from all its shots if static, its latest smoothed fix if moving)");
  cmd.add_option("B", o.b, "Name of the second target (likewise)");
  cmd.add_flag("--all", o.all,
    fmt::format("Every pair of targets (1-2, 1-3, ..., 2-3, ... in the order of their first shots), as a table (or a "
                "JSON array); above {} pairs only with --limit",
      kMeasureAllPairLimit));
  cmd.add_option("--limit", o.limit, "With --all: only the first N pairs (all of them when there are fewer)")
    ->type_name("N")
    ->check(CLI::Validator(
      [](std::string& v) {
        return v.find_first_not_of("0123456789") == std::string::npos && !v.empty()
          ? std::string()
          : fmt::format("'{}' is not a count (expected a whole number N >= 0)", v);
      },
      ""));
  cmd.add_flag("--json", o.json,
    "Print one JSON object (an array with --all): from, to, slant_range, horizontal_range, height_difference, "
    "azimuth, elevation, sigma (their 1-sigma uncertainty); with --crs or --geoid also crs and geoid of the two "
    "targets");
  add_crs_options(cmd, o.crs);
  add_display_options(cmd);
}

namespace
{

// The targets measured from and to: the name, the position and the estimate's errors (storage
// `row_errors`) of each named target's latest row (measure_report.hpp `latest_row`).
struct PairEnds
{
  std::vector<std::string> names;
  std::vector<Geodetic> positions;
  std::vector<EstimateErrors> terms;

  void add(const storage::TargetRow& r)
  {
    names.push_back(r.name);
    positions.push_back(r.position);
    terms.push_back(storage::row_errors(r));
  }
  void clear()
  {
    names.clear();
    positions.clear();
    terms.clear();
  }
  [[nodiscard]] std::size_t size() const { return names.size(); }
};

// Each named target of the session in order, as the row it is measured from; false stops.
template <typename F>
void for_each_latest(const storage::Project& project, const std::string& session, F&& f)
{
  project.for_each_named_chunk(session, false,
    [&](std::span<const storage::TargetRow> shots, std::span<const storage::NamedTarget> targets) {
      for (const storage::NamedTarget& t : targets)
      {
        if (!f(latest_row(shots, t)))
        {
          return false;
        }
      }
      return true;
    });
}

// Writes the pairs as text, a megabyte at a time: one JSON object a pair with the keys and
// numbers measure_json gives (shortest round-trip digits, NaN as null), or the table's rows.
class PairWriter
{
public:
  explicit PairWriter(bool json) : json_(json)
  {
    if (json_)
    {
      fmt::format_to(out(), "[");
    }
    else
    {
      fmt::format_to(out(), "{:<16} {:<16} {:>14} {:>14} {:>12} {:>12} {:>11}\n", "from", "to", "slant (m)",
        "horizontal (m)", "dh (m)", "azimuth", "elevation");
    }
  }

  // `pairs` index into `names`.
  void write(std::span<const PairMeasure> pairs, std::span<const std::string> names)
  {
    for (const PairMeasure& m : pairs)
    {
      if (json_)
      {
        fmt::format_to(out(), "{}{{\"from\":{},\"to\":{},", first_ ? "" : ",", quoted(names[m.from]),
          quoted(names[m.to]));
        measures(m.inverse.slant_range, m.inverse.horizontal_range, m.inverse.height_difference, m.inverse.azimuth,
          m.inverse.elevation);
        fmt::format_to(out(), ",\"sigma\":{{");
        measures(m.sigma.slant_range, m.sigma.horizontal_range, m.sigma.height_difference, m.sigma.azimuth,
          m.sigma.elevation);
        fmt::format_to(out(), "}}}}");
      }
      else
      {
        fmt::format_to(out(), "{:<16} {:<16} {:>14.4f} {:>14.4f} {:>12.4f} {:>12.6f} {:>11.6f}\n", names[m.from],
          names[m.to], m.inverse.slant_range, m.inverse.horizontal_range, m.inverse.height_difference,
          m.inverse.azimuth, m.inverse.elevation);
      }
      first_ = false;
      flush(false);
    }
  }

  void finish()
  {
    if (json_)
    {
      fmt::format_to(out(), "]\n");
    }
    flush(true);
  }

private:
  std::back_insert_iterator<fmt::memory_buffer> out() { return std::back_inserter(buffer_); }

  static std::string quoted(const std::string& name)
  {
    return nlohmann::json(name).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }

  void number(double v)
  {
    if (std::isfinite(v))
    {
      fmt::format_to(out(), "{}", v);
    }
    else
    {
      fmt::format_to(out(), "null");
    }
  }

  // The five keys of `inverse --json`, the same for a measure and for its sigmas.
  void measures(double slant, double horizontal, double dh, double azimuth, double elevation)
  {
    fmt::format_to(out(), "\"slant_range\":");
    number(slant);
    fmt::format_to(out(), ",\"horizontal_range\":");
    number(horizontal);
    fmt::format_to(out(), ",\"height_difference\":");
    number(dh);
    fmt::format_to(out(), ",\"azimuth\":");
    number(azimuth);
    fmt::format_to(out(), ",\"elevation\":");
    number(elevation);
  }

  void flush(bool force)
  {
    if (force || buffer_.size() > (std::size_t{1} << 20))
    {
      std::cout.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
      buffer_.clear();
    }
  }

  bool json_;
  bool first_ = true;
  fmt::memory_buffer buffer_;
};

// Pairs computed a block at a time (core pairs.hpp `measure_pairs`).
constexpr std::size_t kPairBlock = std::size_t{1} << 16;
// Up to this many targets are held at once (under a kilobyte each: name, position, shot terms);
// with more (only with --limit: kMeasureAllPairLimit pairs need 1415 targets), each first target
// of the pairs is a pass over the session, so --limit N costs about N / n passes.
constexpr std::size_t kTargetsHeld = 65536;

void measure_all(const storage::Project& project, const std::string& session, const MeasureOptions& o)
{
  const auto n = static_cast<std::uint64_t>(project.named_target_count(session));
  const std::uint64_t total = n < 2 ? 0 : n * (n - 1) / 2;
  if (o.limit < 0 && total > kMeasureAllPairLimit)
  {
    throw UsageError(fmt::format("{}: session '{}' has {} targets, {} pairs: measure --all measures at most {} pairs "
                                 "unless told (expected --limit N for the first N pairs, in the order 1-2, 1-3, ..., "
                                 "2-3, ..., or two targets A B, or another --session)",
      project.file().string(), session, n, total, kMeasureAllPairLimit));
  }
  std::uint64_t remaining = o.limit < 0 ? total : std::min<std::uint64_t>(total, static_cast<std::uint64_t>(o.limit));
  const BatchOptions threads{.threads = 0};
  PairWriter writer(o.json);
  if (n <= kTargetsHeld)
  {
    PairEnds ends;
    for_each_latest(project, session, [&](const storage::TargetRow& r) {
      ends.add(r);
      return true;
    });
    for (std::size_t first = 0; remaining > 0; first += kPairBlock)
    {
      const std::vector<PairMeasure> pairs = measure_pairs(
        ends.positions, ends.terms, first, static_cast<std::size_t>(std::min<std::uint64_t>(kPairBlock, remaining)), threads);
      if (pairs.empty())
      {
        break;
      }
      writer.write(pairs, ends.names);
      remaining -= pairs.size();
    }
    writer.finish();
    return;
  }
  // Many targets: the pairs of target i (i-(i+1), i-(i+2), ...) from one pass over the session,
  // a block of later targets at a time, with target i first in the block.
  for (std::size_t i = 0; remaining > 0 && i + 1 < n; ++i)
  {
    PairEnds block;
    std::size_t index = 0;
    const auto measure_block = [&] {
      const std::vector<PairMeasure> pairs = measure_pairs(block.positions, block.terms, 0,
        static_cast<std::size_t>(std::min<std::uint64_t>(block.size() - 1, remaining)), threads);
      writer.write(pairs, block.names);
      remaining -= pairs.size();
      // Keep target i, drop the later ones measured.
      block.names.resize(1);
      block.positions.resize(1);
      block.terms.resize(1);
    };
    for_each_latest(project, session, [&](const storage::TargetRow& r) {
      if (index++ < i)
      {
        return true;
      }
      block.add(r);
      if (block.size() > kPairBlock / 16)
      {
        measure_block();
      }
      return remaining > 0;
    });
    if (remaining > 0 && block.size() > 1)
    {
      measure_block();
    }
  }
  writer.finish();
}

} // namespace

void run_measure(const storage::Project& project, const std::string& session, const MeasureOptions& o)
{
  if (!o.all && (o.a.empty() || o.b.empty()))
  {
    throw UsageError("measure needs two target names A B, or --all (expected 'measure A B' or 'measure --all', "
                     "after the project FILE for tnav measure)");
  }
  if (o.all && !o.a.empty())
  {
    throw UsageError(fmt::format("--all measures every pair: '{}' is not expected with it", o.a));
  }
  if (!o.all && o.limit >= 0)
  {
    throw UsageError("--limit is for --all (expected 'measure --all --limit N')");
  }
  if (o.all && (!o.crs.crs.empty() || !o.crs.geoid.empty()))
  {
    throw UsageError("--crs and --geoid are for one pair (expected 'measure A B --crs CODE'; 'targets --crs CODE' "
                     "lists every target in the CRS)");
  }
  const CrsOutput crs(o.all ? o.crs : with_session_crs(o.crs, project, project.session(session)));
  if (o.all)
  {
    measure_all(project, session, o);
    return;
  }
  const std::vector<storage::TargetRow> rows = project.targets(session);
  const LatestTargets targets(rows);
  const std::string where = fmt::format("session '{}'", session);
  const std::string file = project.file().string();
  const storage::TargetRow& a = targets.find(o.a, file, where);
  const storage::TargetRow& b = targets.find(o.b, file, where);
  if (o.json)
  {
    nlohmann::ordered_json j = measure_json(a, b);
    crs.add_json(j, a.position, b.position);
    print_json(j);
    return;
  }
  print_measure(a, b, &crs);
}

} // namespace tnav::ops
