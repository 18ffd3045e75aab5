#include "progress.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <string_view>

#include <sys/ioctl.h>
#include <unistd.h>

namespace tnav::app
{
namespace
{

// Work shorter than this shows nothing: a bar that flashes for a moment is noise.
constexpr auto kQuietFor = std::chrono::seconds(1);
constexpr auto kRedrawEvery = std::chrono::milliseconds(100);

int terminal_width(std::FILE* out)
{
  winsize ws{};
  if (::ioctl(::fileno(out), TIOCGWINSZ, &ws) == 0 && ws.ws_col >= 20)
  {
    return ws.ws_col;
  }
  return 80;
}

} // namespace

bool Progress::stderr_is_terminal()
{
  const char* term = std::getenv("TERM");
  return ::isatty(STDERR_FILENO) == 1 && (term == nullptr || std::string_view(term) != "dumb");
}

Progress::Progress(std::string label, std::size_t total)
  : Progress(std::move(label), total, stderr, stderr_is_terminal())
{
}

Progress::Progress(std::string label, std::size_t total, std::FILE* out, bool enabled)
  : out_(out)
  , enabled_(enabled)
  , label_(std::move(label))
  , total_(total)
  , start_(std::chrono::steady_clock::now())
{
  if (enabled_)
  {
    ticker_ = std::thread([this] { run(); });
  }
}

Progress::~Progress()
{
  done();
}

void Progress::phase(std::string label, std::size_t total)
{
  const std::lock_guard lock(mutex_);
  label_ = std::move(label);
  total_ = total;
  done_.store(0, std::memory_order_relaxed);
}

void Progress::done()
{
  {
    const std::lock_guard lock(mutex_);
    if (stop_)
    {
      return;
    }
    stop_ = true;
  }
  wake_.notify_all();
  if (ticker_.joinable())
  {
    ticker_.join();
  }
}

void Progress::without_line(const std::function<void()>& print)
{
  const std::lock_guard lock(mutex_);
  if (drawn_)
  {
    std::fprintf(out_, "\r\033[K");
    std::fflush(out_);
  }
  print();
}

std::string Progress::line(
  const std::string& label, double seconds, std::size_t done, std::size_t total, std::size_t frame, int width)
{
  static constexpr std::string_view kSpinner = "|/-\\";
  if (total == 0)
  {
    return fmt::format("{} {} {:.1f} s", label, kSpinner[frame % kSpinner.size()], seconds);
  }
  const double fraction = std::clamp(static_cast<double>(done) / static_cast<double>(total), 0.0, 1.0);
  const std::string tail = fmt::format(" {:3.0f}% {:.1f} s", 100 * fraction, seconds);
  const int bar = std::clamp(width - static_cast<int>(label.size() + tail.size()) - 4, 10, 40);
  const int full = static_cast<int>(fraction * bar);
  return fmt::format("{} [{}{}]{}", label, std::string(static_cast<std::size_t>(full), '#'),
    std::string(static_cast<std::size_t>(bar - full), '.'), tail);
}

void Progress::run()
{
  std::unique_lock lock(mutex_);
  std::size_t frame = 0;
  const int width = terminal_width(out_);
  while (!stop_)
  {
    wake_.wait_for(lock, kRedrawEvery, [this] { return stop_; });
    if (stop_)
    {
      break;
    }
    const auto elapsed = std::chrono::steady_clock::now() - start_;
    if (elapsed < kQuietFor)
    {
      continue;
    }
    std::string text = line(label_, std::chrono::duration<double>(elapsed).count(),
      done_.load(std::memory_order_relaxed), total_, frame++, width);
    if (static_cast<int>(text.size()) > width - 1)
    {
      text.resize(static_cast<std::size_t>(width - 1));
    }
    std::fprintf(out_, "\r\033[K%s", text.c_str());
    std::fflush(out_);
    drawn_ = true;
  }
  if (drawn_)
  {
    std::fprintf(out_, "\r\033[K");
    std::fflush(out_);
  }
}

} // namespace tnav::app
