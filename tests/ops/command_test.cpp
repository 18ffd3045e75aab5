// The syntax line the survey shell's help shows for a CLI11 definition (ops::command_syntax), and
// the shell's older positional forms beside the subcommands' options.

#include <tnav/ops/command.hpp>
#include <tnav/ops/export.hpp>
#include <tnav/ops/measure.hpp>

#include <tnav/core/error.hpp>

#include <gtest/gtest.h>

namespace tnav::ops
{
namespace
{

TEST(CommandSyntax, PositionalsNestInOrderAndPairsShareTheirBrackets)
{
  CLI::App app("", "observer");
  std::string position, heading, pitch, roll;
  app.add_option("POSITION", position)->type_name("LAT,LON,H");
  CLI::Option* h = app.add_option("HEADING", heading);
  CLI::Option* p = app.add_option("PITCH", pitch);
  app.add_option("ROLL", roll);
  h->needs(p);
  p->needs(h);
  EXPECT_EQ(command_syntax(app), "observer [LAT,LON,H [HEADING PITCH [ROLL]]]");
}

TEST(CommandSyntax, RequiredPositionalsAndAGrammarOfWords)
{
  CLI::App app("", "sight");
  std::string name;
  std::vector<std::string> words;
  app.add_option("NAME", name)->required();
  app.add_option("WORDS", words)->type_name("[HEADING PITCH] RANGE");
  EXPECT_EQ(command_syntax(app), "sight NAME [HEADING PITCH] RANGE");
}

TEST(CommandSyntax, OptionsOneByOneOrAsOptionsWhenTheLineIsLong)
{
  CLI::App app("", "measure");
  MeasureOptions o;
  define_measure(app, o, Front::shell);
  EXPECT_EQ(command_syntax(app, 140),
    "measure [A [B]] [--all] [--limit N] [--json] [--crs CODE] [--geoid GRID] [--strict-crs] [--units m|ft|usft] "
    "[--angle-units deg|mil]");
  EXPECT_EQ(command_syntax(app, 20), "measure [A [B]] [OPTIONS]");
  CLI::App sub("", "measure");
  define_measure(sub, o, Front::subcommand);
  EXPECT_EQ(command_syntax(sub), "measure FILE [A [B]] [OPTIONS]");
  EXPECT_EQ(command_syntax(sub, 160),
    "measure FILE [A [B]] [--session S] [--all] [--limit N] [--json] [--crs CODE] [--geoid GRID] [--strict-crs] "
    "[--units m|ft|usft] [--angle-units deg|mil]");
}

TEST(CommandSyntax, AGroupOfOptionsShowsAsItsFirst)
{
  CLI::App app("", "x");
  std::string a, b;
  app.add_option("--alpha", a)->type_name("A")->group("Model");
  app.add_option("--beta", b)->type_name("B")->group("Model");
  EXPECT_EQ(command_syntax(app), "x [--alpha ...]");
}

TEST(PositionalOrOption, TheOneGivenAndNotBoth)
{
  EXPECT_EQ(positional_or_option("geojson", "", "--format"), "geojson");
  EXPECT_EQ(positional_or_option("", "kml", "--format"), "kml");
  EXPECT_EQ(positional_or_option("", "", "--format"), "");
  EXPECT_THROW((void)positional_or_option("geojson", "kml", "--format"), UsageError);
}

TEST(SharedDefinitions, TheShellTakesTheSubcommandsOptionsWithoutFileAndSession)
{
  CLI::App sub("", "export");
  CLI::App shell("", "export");
  ExportOptions a, b;
  define_export(sub, a, Front::subcommand);
  define_export(shell, b, Front::shell);
  EXPECT_NE(sub.get_option_no_throw("--session"), nullptr);
  EXPECT_EQ(shell.get_option_no_throw("--session"), nullptr);
  for (const char* name : {"--format", "--output"})
  {
    ASSERT_NE(shell.get_option_no_throw(name), nullptr) << name;
    EXPECT_EQ(shell.get_option(name)->get_description(), sub.get_option(name)->get_description()) << name;
  }
  shell.parse(std::string("geojson out.json"), false);
  EXPECT_EQ(b.format_word, "geojson");
  EXPECT_EQ(b.out_word, "out.json");
}

} // namespace
} // namespace tnav::ops
