#pragma once
/// @file
/// Progress bars on the terminal for work that takes more than a second (import, simulate).
///
/// Drawn on stderr only when stderr is a terminal (isatty), and only once the work has run for a
/// second: pipes, logs and tests never see a byte of it. A ticker thread redraws the line ten
/// times a second, so work that cannot report how far it is (one library call) still shows that it
/// is alive (a spinner and the elapsed time); work that can, calls `set` and gets a bar.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdio>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace tnav::app
{

/// One progress line. Thread-safe: `set` may be called from any thread. The line is erased when
/// the Progress is destroyed (or `done` is called), so what the command prints next starts clean.
class Progress
{
public:
  /// `label` says what is done ("import: storing 10000 observations"); `total` is the amount of
  /// work in the caller's units (0: unknown, a spinner).
  explicit Progress(std::string label, std::size_t total = 0);
  /// The same, writing to `out` when `enabled` (tests draw into a file).
  Progress(std::string label, std::size_t total, std::FILE* out, bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  /// How much of `total` is done.
  void set(std::size_t done) noexcept { done_.store(done, std::memory_order_relaxed); }
  /// Starts another phase: a new label and total, the clock keeps running.
  void phase(std::string label, std::size_t total = 0);
  /// Stops drawing and erases the line.
  void done();
  /// Runs `print` (which writes messages, e.g. warnings on stderr) with the line erased, so the
  /// messages do not run into it; the line comes back at the next redraw.
  void without_line(const std::function<void()>& print);

  /// Whether progress is drawn on stderr: it is a terminal and TERM is not "dumb".
  [[nodiscard]] static bool stderr_is_terminal();
  /// The line drawn for `label` after `seconds` with `done` of `total` (0: unknown) and a spinner
  /// at `frame` (for tests and the ticker).
  [[nodiscard]] static std::string line(
    const std::string& label, double seconds, std::size_t done, std::size_t total, std::size_t frame, int width);

private:
  void run();

  std::FILE* out_;
  bool enabled_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::string label_;
  std::size_t total_ = 0;
  std::atomic<std::size_t> done_{0};
  bool stop_ = false;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::thread ticker_;
};

} // namespace tnav::app
