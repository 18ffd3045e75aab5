#include "cli.hpp"

#include <tnav/app/version.hpp>
#include <tnav/core/error.hpp>
#include <tnav/core/parse.hpp>

#include <fmt/format.h>

#include <exception>
#include <iostream>

namespace tnav::app
{

double number_option(const std::string& value, std::string_view option)
{
  try
  {
    return parse_number(value, option);
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
}

Geodetic position_option(const std::string& value, std::string_view option)
{
  try
  {
    return parse_geodetic(value, option);
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
}

double angle_option(const std::string& value, std::string_view option)
{
  try
  {
    return parse_angle(value, option);
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
}

double length_option(const std::string& value, std::string_view option)
{
  try
  {
    return parse_length(value, option);
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
}

int run(int argc, char** argv)
{
  CLI::App app{"tnav: WGS84 positions of targets that carry no sensor, from a GNSS/INS observer "
               "and a laser range finder.",
    "tnav"};
  app.set_version_flag("--version", fmt::format("tnav {}", version), "Print the version and exit");
  app.require_subcommand(1);
  app.fallthrough(false);
  add_locate(app);
  add_inverse(app);
  add_bench(app);
  add_calibrate(app);
  add_simulate(app);
  add_new(app);
  add_import(app);
  add_sessions(app);
  add_targets(app);
  add_measure(app);
  add_export(app);
  add_rename(app);
  add_delete(app);
  add_restore(app);
  add_snapshot(app);
  add_view(app);
  add_nmea(app);
  add_demo(app);
  add_survey(app);
  add_repair(app);
  add_report(app);
  add_merge(app);
  add_cot_send(app);
  add_push(app);
  add_pull(app);
  add_crs(app);

  try
  {
    if (argc > 1 && argv[1][0] != '-')
    {
      std::string names;
      bool known = false;
      for (const CLI::App* sub : app.get_subcommands({}))
      {
        known = known || sub->get_name() == argv[1];
        names += (names.empty() ? "" : ", ") + sub->get_name();
      }
      if (!known)
      {
        throw UsageError(fmt::format("'{}' is not a tnav command (expected one of: {})", argv[1], names));
      }
    }
    app.parse(argc, argv);
    return 0;
  }
  catch (const CLI::ParseError& e)
  {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success))
    {
      return app.exit(e); // --help, --version
    }
    std::cerr << fmt::format("tnav: error: {} (see 'tnav --help')\n", e.what());
    return 2;
  }
  catch (const UsageError& e)
  {
    std::cerr << "tnav: error: " << e.what() << '\n';
    return 2;
  }
  catch (const Error& e)
  {
    std::cerr << "tnav: error: " << e.what() << '\n';
    return 1;
  }
  catch (const std::exception& e)
  {
    std::cerr << "tnav: internal error: " << e.what() << '\n';
    return 1;
  }
}

} // namespace tnav::app
