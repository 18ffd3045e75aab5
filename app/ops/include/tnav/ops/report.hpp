#pragma once
/// @file
/// The survey report: one self-contained HTML file of a session (its set-up, sensor model,
/// calibration with its residuals and test, the named targets with grid coordinates and heights
/// above the geoid, the tracks, two snapshots and the plots), to hand to a client. Every number in
/// it comes from the same functions as `targets --json`, `calibrate` and `export`.

#include <tnav/ops/command.hpp>

#include <tnav/storage/project.hpp>

#include <string>

namespace tnav::ops
{

struct ReportOptions
{
  std::string file;
  std::string session;
  std::string out;          ///< -o, the HTML file
  bool pictures = true;     ///< render the snapshots (--no-pictures leaves them out)
  std::string size = "1000x650";
  std::string version;       ///< tnav's, printed in the report
};

/// The definition of `tnav report`.
void define_report(CLI::App& cmd, ReportOptions& options);

/// What the report was made of, for the command's last line.
struct ReportSummary
{
  std::size_t targets = 0;
  std::size_t tracks = 0;
  std::size_t pictures = 0;
  std::size_t plots = 0;
};

/// The report of `session` as one HTML document. `project_checksum` is the SHA-256 of the project
/// file as read (hex). Snapshots are rendered off-screen when `options.pictures` (a viz RenderError
/// when nothing can render: the message names --no-pictures).
[[nodiscard]] std::string report_html(const storage::Project& project, const storage::SessionInfo& session,
  const ReportOptions& options, const std::string& project_checksum, ReportSummary& summary);

/// The SHA-256 of a file's bytes, as 64 lowercase hex digits; a tnav::Error naming the file when it
/// cannot be read.
[[nodiscard]] std::string file_sha256(const std::string& file);

/// `tnav report`: writes the report through `write_file` (never over the project file) and prints
/// what it holds.
void run_report(const ReportOptions& options);

} // namespace tnav::ops
