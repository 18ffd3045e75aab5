// tnav nmea2csv: a device stream (NMEA 0183 and TruPulse sentences) to an observation CSV;
// tnav simulate-log: a simulated survey as the devices would stream it.

#include "cli.hpp"
#include "device_input.hpp"

#include <tnav/ops/output.hpp>
#include <tnav/ops/write_file.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/io/csv.hpp>
#include <tnav/core/io/nmea.hpp>
#include <tnav/core/time.hpp>
#include <tnav/simulation/nmea_simulation.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <iostream>
#include <algorithm>
#include <memory>
#include <sstream>
#include <vector>

namespace tnav::app
{
namespace
{

struct Nmea2CsvOptions
{
  std::string log;
  std::string output;
  int baud = 4800;
  std::string attitude = "laser";
  double max_fix_age = NmeaOptions{}.max_fix_age;
  double max_attitude_age = NmeaOptions{}.max_attitude_age;
  std::string date;
  bool refuse_dead_reckoning = false;
  NetOptions net;
  bool quiet = false;
  bool json = false;
};

/// The counts as one JSON object: the contract's keys first (docs/developer-guide.md), then the
/// reader's other figures.
nlohmann::ordered_json counts_json(const NmeaCounts& c)
{
  nlohmann::ordered_json types = nlohmann::ordered_json::object();
  for (const auto& [type, n] : c.unknown_types)
  {
    types[type] = n;
  }
  nlohmann::ordered_json gpsd_unused = nlohmann::ordered_json::object();
  for (const auto& [cls, n] : c.gpsd_unused)
  {
    gpsd_unused[cls] = n;
  }
  return {{"lines", c.lines}, {"sentences", c.sentences}, {"shots", c.shots}, {"bad_checksum", c.bad_checksum},
    {"malformed", c.malformed}, {"unknown", c.unknown}, {"rejected", c.rejected}, {"noise", c.noise},
    {"refused_fixes", c.refused_fixes}, {"dead_reckoning", c.dead_reckoning}, {"geoid_filled", c.geoid_filled},
    {"unknown_types", types}, {"gpsd_reports", c.gpsd_reports}, {"gpsd_carried", c.gpsd_carried},
    {"gpsd_unused", gpsd_unused}};
}

void run_nmea2csv(const Nmea2CsvOptions& o)
{
  NmeaOptions options;
  options.attitude_source = o.attitude == "ins" ? AttitudeSource::ins : AttitudeSource::laser;
  options.max_fix_age = o.max_fix_age;
  options.max_attitude_age = o.max_attitude_age;
  options.refuse_dead_reckoning = o.refuse_dead_reckoning;
  options.gpsd = is_gpsd_url(o.log);
  if (!o.date.empty())
  {
    try
    {
      options.date = parse_date(o.date, "--date");
    }
    catch (const ParseError& e)
    {
      throw UsageError(e.what());
    }
  }
  const bool to_stdout = o.output == "-";
  // A file is written through a temporary file beside it, renamed into place at the end.
  std::vector<ops::KeptFile> keep;
  if (o.log != "-" && !is_net_url(o.log))
  {
    keep.push_back({o.log, "the stream being read"});
  }
  if (!to_stdout)
  {
    ops::check_output(o.output, keep);
  }
  DeviceInput input(o.log, o.baud, o.net);
  NmeaReader reader(o.log == "-" ? "<stdin>" : o.log, options);
  const auto convert = [&](std::ostream& out) {
    std::size_t reported = 0;
    std::size_t noted = 0;
    const auto drain = [&](const std::vector<NmeaShot>& shots) {
      std::vector<Sighting> rows;
      for (const NmeaShot& s : shots)
      {
        rows.push_back(s.sighting);
      }
      // The header once, then each shot as it is settled: a live stream shows its shots at once.
      std::ostringstream text;
      write_observations_csv(text, rows);
      std::string body = text.str();
      if (reader.counts().shots > rows.size())
      {
        body.erase(0, body.find('\n') + 1);
      }
      if (!rows.empty())
      {
        out << body << std::flush;
      }
      for (; reported < reader.issues().size(); ++reported)
      {
        if (!o.quiet)
        {
          std::cerr << "tnav: warning: " << reader.issues()[reported].message << '\n';
        }
      }
      for (; noted < reader.notes().size(); ++noted)
      {
        if (!o.quiet)
        {
          std::cerr << "tnav: note: " << reader.notes()[noted] << '\n';
        }
      }
    };
    // Bytes as they come (a live stream's lines at once), lines ending at LF, CR or CR LF.
    std::streambuf& in = *input.stream().rdbuf();
    std::vector<char> buffer(1 << 16);
    while (in.sgetc() != std::char_traits<char>::eof())
    {
      const std::streamsize n =
        in.sgetn(buffer.data(), std::min<std::streamsize>(std::max<std::streamsize>(in.in_avail(), 1),
                                  static_cast<std::streamsize>(buffer.size())));
      if (n <= 0)
      {
        break;
      }
      drain(reader.feed_data(std::string_view(buffer.data(), static_cast<std::size_t>(n))));
    }
    drain(reader.finish());
    if (!o.quiet)
    {
      for (const std::string& line : nmea_summary(reader.counts(), o.log == "-" ? "<stdin>" : o.log))
      {
        std::cerr << "tnav: note: " << line << '\n';
      }
    }
    if (reader.counts().shots == 0)
    {
      std::vector<Sighting> none;
      write_observations_csv(out, none);
    }
    out.flush();
  };
  if (to_stdout)
  {
    convert(std::cout);
  }
  else
  {
    ops::write_file(o.output, [&](ops::PendingFile& f) { convert(f.stream()); }, keep);
  }
  const NmeaCounts& c = reader.counts();
  if (o.json)
  {
    ops::print_json(counts_json(c));
  }
  else if (!to_stdout)
  {
    ops::Table(fmt::format("{} -> {}", o.log, o.output))
      .row("lines", std::to_string(c.lines))
      .row("sentences read", std::to_string(c.sentences))
      .row("shots written", std::to_string(c.shots))
      .row("bad checksum", std::to_string(c.bad_checksum))
      .row("malformed", std::to_string(c.malformed))
      .row("unknown sentences", std::to_string(c.unknown))
      .row("rejected shots", std::to_string(c.rejected))
      .row("lines with noise", std::to_string(c.noise))
      .row("GGA not used as fixes", std::to_string(c.refused_fixes))
      .row("dead-reckoning fixes", std::to_string(c.dead_reckoning))
      .row("separations from EGM96", std::to_string(c.geoid_filled))
      .print();
  }
}

struct SimulateLogOptions
{
  std::string out;
  std::uint64_t seed = 1;
};

void write_text(const std::filesystem::path& path, const std::string& text)
{
  ops::write_file(path, [&](ops::PendingFile& f) { f.stream() << text; });
}

void run_simulate_log(const SimulateLogOptions& o)
{
  const std::filesystem::path dir(o.out);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
  {
    throw Error(fmt::format("{}: cannot create the output directory{}", o.out, ec ? ": " + ec.message() : ""));
  }
  NmeaSimulationOptions options;
  options.seed = o.seed;
  const NmeaSimulation sim = simulate_nmea_log(options);
  write_text(dir / "survey.nmea", sim.log);
  write_text(dir / "references.csv", fmt::format("name,lat,lon,h,sigma\n{},{:.9f},{:.9f},{:.4f},{}\n", sim.reference.name,
    sim.reference.position.lat, sim.reference.position.lon, sim.reference.position.h, sim.reference.sigma));
  std::string truth = "time,kind,name,lat,lon,h,rejected\n";
  for (const SimulatedShot& s : sim.shots)
  {
    truth += fmt::format("{},{},{},{:.9f},{:.9f},{:.4f},{}\n", format_time_iso8601(s.time), to_string(s.kind), s.name,
      s.target.lat, s.target.lon, s.target.h, s.rejected ? "true" : "false");
  }
  write_text(dir / "truth.csv", truth);
  std::cout << fmt::format("wrote survey.nmea ({} shots, {} corrupt lines), references.csv and truth.csv to {}\n",
    sim.shots.size(), sim.corrupt_lines, dir.string());
}

} // namespace

void add_nmea(CLI::App& app)
{
  auto opts = std::make_shared<Nmea2CsvOptions>();
  CLI::App* cmd = app.add_subcommand("nmea2csv",
    "Convert a device stream (NMEA 0183 GGA, RMC, GST, HDT, THS, PASHR, TruPulse PLTIT,HV and PTNAV,TGT) to an "
    "observation CSV");
  cmd->add_option("LOG", opts->log,
       "The stream: a file, a FIFO, '-' for standard input, a serial device, tcp://HOST:PORT (a device's NMEA "
       "server), udp://[HOST:]PORT (datagrams sent to this port) or gpsd://[HOST[:PORT]] (gpsd's TPV, ATT, SKY "
       "and GST reports and its devices' NMEA)")
    ->required();
  cmd->add_option("-o,--output", opts->output, "The observation CSV to write ('-' for standard output, row by row)")
    ->type_name("OBS.csv")
    ->required();
  cmd->add_option("--baud", opts->baud, "Baud rate of a serial device (8N1, raw)")->type_name("N");
  cmd->add_option("--attitude", opts->attitude,
       "Heading and pitch from the laser (its compass and inclinometer; the INS when the azimuth is empty) or "
       "from the INS")
    ->check(CLI::IsMember({"laser", "ins"}));
  cmd->add_option("--max-fix-age", opts->max_fix_age, "Seconds from a shot to the nearest GNSS fix it may use")
    ->type_name("S")
    ->check(CLI::Range(0.0, 3600.0));
  cmd->add_option("--max-attitude-age", opts->max_attitude_age,
       "Seconds from a shot to the nearest INS attitude it may use")
    ->type_name("S")
    ->check(CLI::Range(0.0, 3600.0));
  cmd->add_option("--reconnect", opts->net.reconnect_s,
       "Seconds to keep connecting again after a tcp:// or gpsd:// connection drops (0: end the stream there)")
    ->type_name("S")
    ->check(CLI::Range(0.0, 86400.0));
  cmd->add_option("--idle", opts->net.idle_s,
       "End a network stream after this many seconds without data (0: never)")
    ->type_name("S")
    ->check(CLI::Range(0.0, 86400.0));
  cmd->add_option("--date", opts->date,
       "The UTC date of the log's first day, for a log without RMC sentences (an RMC's date wins once it comes)")
    ->type_name("YYYY-MM-DD");
  cmd->add_flag("--refuse-dead-reckoning", opts->refuse_dead_reckoning,
    "Refuse GGA fixes of quality 6 (dead reckoning) instead of using them with a note");
  cmd->add_flag("-q,--quiet", opts->quiet, "Do not print each bad line, rejected shot and note on stderr");
  cmd->add_flag("--json", opts->json, "Print the counts as one JSON object");
  cmd->callback([opts] { run_nmea2csv(*opts); });

  auto sim = std::make_shared<SimulateLogOptions>();
  CLI::App* s = app.add_subcommand("simulate-log",
    "Simulate a survey as the devices stream it: DIR/survey.nmea, DIR/references.csv, DIR/truth.csv");
  s->add_option("--out", sim->out, "Output directory")->type_name("DIR")->required();
  s->add_option("--seed", sim->seed, "Seed of the random draws")->type_name("N");
  s->callback([sim] { run_simulate_log(*sim); });
}

} // namespace tnav::app
