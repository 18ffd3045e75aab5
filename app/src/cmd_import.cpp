// tnav import: observations (and reference points) into a session, atomically.

#include "cli.hpp"
#include "progress.hpp"

#include <tnav/ops/crs_output.hpp>
#include <tnav/ops/output.hpp>
#include <tnav/ops/project_io.hpp>
#include <tnav/ops/sensor_options.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/io/csv.hpp>
#include <tnav/core/io/nmea.hpp>

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

namespace tnav::app
{
namespace
{

struct ImportCmdOptions
{
  std::string file;
  std::string observations;
  std::string references;
  std::string references_crs;
  std::string observer_crs;
  bool strict_crs = false;
  std::string session;
  std::string date;
  bool refuse_dead_reckoning = false;
  bool allow_duplicates = false;
  bool json = false;
  ops::SensorOptions sensor;
};

struct Observations
{
  std::vector<Sighting> sightings;
  std::vector<ShotSigma> reported; ///< a device log's: the 1-sigma it reported for each shot
  ObservationFormat format = ObservationFormat::csv;
  std::size_t log_issues = 0; ///< bad lines and rejected shots of a device log
  std::size_t log_unused = 0; ///< well-formed sentences of a device log that tnav does not read
};

/// An observation CSV or a device log (nmea.hpp), told apart by content. A CSV with a bad row is
/// an error (nothing is imported); a log's bad lines and rejected shots are reported on stderr and
/// the rest is imported.
Observations read_observations(
  const std::string& path, const NmeaOptions& options, const std::optional<Crs>& observer_crs, Progress& progress)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    throw Error(fmt::format("{}: cannot open the file for reading", path));
  }
  Observations out;
  out.format = detect_observation_format(in);
  if (out.format == ObservationFormat::csv)
  {
    out.sightings = observer_crs ? read_observations_csv(in, path, *observer_crs) : read_observations_csv(in, path);
    return out;
  }
  if (observer_crs)
  {
    throw UsageError(fmt::format("--observer-crs is for an observation CSV (its x, y, z columns); {} is a device "
                                 "log, whose positions are WGS84 (expected no --observer-crs with it)",
      path));
  }
  const NmeaLog log = read_nmea_log(in, path, options);
  progress.without_line([&] {
    for (const NmeaIssue& issue : log.issues)
    {
      std::cerr << "tnav: warning: " << issue.message << '\n';
    }
    for (const std::string& note : log.notes)
    {
      std::cerr << "tnav: note: " << note << '\n';
    }
    for (const std::string& line : nmea_summary(log.counts, path))
    {
      std::cerr << "tnav: note: " << line << '\n';
    }
  });
  out.log_issues = log.issues.size();
  out.log_unused = log.counts.unknown;
  out.sightings = log.sightings();
  for (const NmeaShot& shot : log.shots)
  {
    out.reported.push_back(shot.sigma);
  }
  if (out.sightings.empty())
  {
    throw Error(fmt::format("{}: the device log has no accepted laser shot (expected PLTIT,HV sentences with a fix "
                            "and an attitude near them)",
      path));
  }
  return out;
}

void run_import(const ImportCmdOptions& o)
{
  // Parse everything before touching the project: a bad row anywhere imports nothing.
  const std::optional<SensorModel> model =
    ops::given(o.sensor) ? std::optional<SensorModel>(ops::sensor_model_from(o.sensor)) : std::nullopt;
  NmeaOptions nmea;
  if (!o.date.empty())
  {
    try
    {
      nmea.date = parse_date(o.date, "--date");
    }
    catch (const ParseError& e)
    {
      throw UsageError(e.what());
    }
  }
  nmea.refuse_dead_reckoning = o.refuse_dead_reckoning;
  const std::optional<Crs> observer_crs =
    o.observer_crs.empty() ? std::nullopt : std::optional<Crs>(ops::input_crs(o.observer_crs, o.strict_crs, "--observer-crs"));
  Progress progress(fmt::format("import: reading {}", o.observations));
  const Observations observations = read_observations(o.observations, nmea, observer_crs, progress);
  const std::vector<Sighting>& sightings = observations.sightings;
  if (o.references.empty() && !o.references_crs.empty())
  {
    throw UsageError("--references-crs is the CRS of the --references file (expected --references REF.csv with it)");
  }
  const std::vector<ReferencePoint> references = o.references.empty()
                                                   ? std::vector<ReferencePoint>{}
                                                   : ops::read_references(o.references, o.references_crs, o.strict_crs);
  storage::Project project = ops::open_project(o.file, true);
  storage::ImportOptions options;
  options.session = o.session.empty() ? std::filesystem::path(o.observations).stem().string() : o.session;
  options.allow_duplicates = o.allow_duplicates;
  options.source = o.observations;
  options.references_source = o.references;
  options.sensor_model = model;
  options.reported = observations.reported;
  progress.phase(fmt::format("import: storing {} observations", sightings.size()));
  const storage::ImportResult r = project.import(sightings, references, options);
  progress.done();
  if (o.json)
  {
    ops::print_json({{"session", options.session}, {"created_session", r.created_session},
      {"observations", r.observations}, {"targets", r.targets}, {"references", r.references}});
    return;
  }
  ops::Table(fmt::format("imported into session '{}'{}", options.session, r.created_session ? " (new)" : ""))
    .row("observations", std::to_string(r.observations))
    .row("targets", std::to_string(r.targets))
    .row("reference points", std::to_string(r.references))
    .row("format", observations.format == ObservationFormat::nmea
                     ? fmt::format("device log ({} bad lines or rejected shots, {} sentences not used)",
                         observations.log_issues, observations.log_unused)
                     : std::string("CSV"))
    .print();
}

} // namespace

void add_import(CLI::App& app)
{
  auto opts = std::make_shared<ImportCmdOptions>();
  CLI::App* cmd = app.add_subcommand("import",
    "Import an observation file (and reference points) into a session, all or nothing");
  cmd->add_option("FILE", opts->file, "The project file (*.gpkg)")->required();
  cmd->add_option("OBS", opts->observations,
       "Observation CSV (time, kind, name, lat, lon, h, heading, pitch, range [, roll]) or a device log "
       "(NMEA 0183 and TruPulse sentences, see tnav nmea2csv), told apart by content")
    ->required();
  cmd->add_option("--references", opts->references,
       "Reference point CSV: name, lat, lon, h [, sigma] (WGS84), or with --references-crs name, x, y, z [, sigma]")
    ->type_name("REF.csv");
  ops::add_references_crs_options(*cmd, opts->references_crs, opts->strict_crs);
  cmd->add_option("--observer-crs", opts->observer_crs,
       "The CRS of the observation CSV's observer positions (any PROJ string: EPSG:32652+5773): its columns x, y, z "
       "then replace lat, lon, h, in the CRS's own axis order and units (the heading stays from true north)")
    ->type_name("CODE");
  cmd->add_option("--session", opts->session, "Session to import into (created if new; default: OBS's file stem)")
    ->type_name("S");
  cmd->add_option("--date", opts->date,
       "A device log's UTC date (of its first day), for a log without RMC sentences")
    ->type_name("YYYY-MM-DD");
  cmd->add_flag("--refuse-dead-reckoning", opts->refuse_dead_reckoning,
    "Refuse a device log's GGA fixes of quality 6 (dead reckoning) instead of using them with a note");
  cmd->add_flag("--allow-duplicates", opts->allow_duplicates,
    "Import observations identical to ones already in the session");
  cmd->add_flag("--json", opts->json,
    "Print one JSON object: session, created_session, observations, targets, references");
  ops::add_sensor_options(*cmd, opts->sensor);
  cmd->footer("The sensor options give a new session's model (kept with it; default: the paper's), under which "
              "the targets' CE90, LE90 and SEP are computed; for an existing session they must repeat its model.");
  cmd->callback([opts] { run_import(*opts); });
}

} // namespace tnav::app
