// tnav survey: the interactive survey, a shell on the terminal and the live window beside it.
//
// Threads: the main thread owns the project and VTK. It runs the window's event loop with a
// repeating timer (or, without a window, waits on its queue) and drains a queue of tasks: the
// shell's command lines and the stream's shots. The shell thread reads lines (libedit on a
// terminal) and waits for each command's answer before prompting again; the input thread reads
// the --input stream and queues its shots. So the project and VTK are only ever touched on the
// main thread, and rendering never blocks line editing.

#include "cli.hpp"
#include "device_input.hpp"
#include "line_reader.hpp"
#include "survey_shell.hpp"

#include <tnav/ops/cot_send.hpp>
#include <tnav/ops/output.hpp>
#include <tnav/ops/project_io.hpp>
#include <tnav/ops/sensor_options.hpp>

#include <tnav/core/error.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/io/nmea.hpp>
#include <tnav/viz/render.hpp>
#include <tnav/viz/viewer.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <future>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include <cerrno>
#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

namespace tnav::app
{
namespace
{

struct SurveyOptions
{
  std::string file;
  std::string session;
  std::string input;
  std::string date;
  int baud = 4800;
  bool no_window = false;
  std::string size = "1024x768";
  ops::SensorOptions sensor;
  ops::GroundOptions ground;
  std::string cot;               ///< --cot URL: the team feed
  ops::TlsOptions cot_tls;       ///< --cot-cert, --cot-key, --cot-ca, --cot-password
  std::string cot_interface;     ///< --cot-interface
};

// How long the shell waits at its end for the team feed to send what is still queued (seconds).
constexpr double kCotFlushSeconds = 10;

// How often the window's timer drains the queue: a shot typed in the shell shows within this.
constexpr int kTickMs = 50;

/// Work for the main thread, from any thread.
class MainQueue
{
public:
  void post(std::function<void()> task)
  {
    {
      const std::lock_guard lock(mutex_);
      tasks_.push_back(std::move(task));
    }
    wake_.notify_all();
  }
  /// Runs what is queued now.
  void drain()
  {
    std::deque<std::function<void()>> now;
    {
      const std::lock_guard lock(mutex_);
      now.swap(tasks_);
    }
    for (auto& task : now)
    {
      task();
    }
  }
  /// Waits up to `timeout` for work, then runs it.
  void wait_and_drain(std::chrono::milliseconds timeout)
  {
    {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, timeout, [this] { return !tasks_.empty(); });
    }
    drain();
  }

private:
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> tasks_;
};

/// The stream's end, which `stream wait` waits for on the shell thread.
struct StreamEnd
{
  std::mutex mutex;
  std::condition_variable cv;
  bool ended = false;

  void set()
  {
    {
      const std::lock_guard lock(mutex);
      ended = true;
    }
    cv.notify_all();
  }
  void wait()
  {
    std::unique_lock lock(mutex);
    cv.wait(lock, [this] { return ended; });
  }
};

class ViewerWindow final : public SurveyWindow
{
public:
  explicit ViewerWindow(viz::Viewer& viewer) : viewer_(viewer) {}
  void show(const ops::LoadedScene& loaded) override
  {
    auto shared = std::make_shared<ops::LoadedScene>(loaded);
    viewer_.set_scene(shared->scene, [shared](std::size_t a, std::size_t b) { return shared->difference(a, b); });
  }
  [[nodiscard]] std::size_t shown_targets() const override { return viewer_.scene().targets.size(); }
  [[nodiscard]] std::vector<std::string> shown_labels() const override
  {
    std::vector<std::string> names;
    for (const auto& [text, box] : viewer_.drawn_labels())
    {
      names.push_back(text);
    }
    std::sort(names.begin(), names.end());
    return names;
  }
  void screenshot(const std::filesystem::path& png) override { viewer_.save_screenshot(png); }
  void show_stream_health(const std::string& text) override { viewer_.set_stream_health(text); }
  [[nodiscard]] std::string shown_stream_health() const override { return viewer_.stream_health_text(); }

private:
  viz::Viewer& viewer_;
};

// Reads the stream on its own thread: lines into the NMEA reader, its shots and issues onto the
// main queue. Polls so that it can be told to stop while a FIFO or serial line is silent.
// The date the shell gives (`date`, --date) reaches the reader through `link`, before the next
// chunk; the reader's health goes back through it after each chunk.
void read_stream(DeviceInput& input, const std::string& source, MainQueue& queue, SurveyShell& shell,
  const std::atomic<bool>& stop, StreamEnd& end, StreamLink& link)
{
  NmeaOptions options;
  options.default_prefix = std::string(kUnnamedStreamPrefix);
  options.gpsd = is_gpsd_url(source);
  NmeaReader reader(source, options);
  std::size_t issues = 0;
  const auto hand_over = [&](std::vector<NmeaShot> shots) {
    for (std::size_t i = issues; i < reader.issues().size(); ++i)
    {
      queue.post([&shell, issue = reader.issues()[i]] { shell.stream_issue(issue); });
    }
    issues = reader.issues().size();
    for (NmeaShot& shot : shots)
    {
      queue.post([&shell, shot = std::move(shot)] { shell.stream_shot(shot); });
    }
  };
  char buffer[4096];
  link.publish(reader);
  while (!stop.load())
  {
    if (const auto date = link.take_date())
    {
      reader.set_date(*date);
    }
    pollfd p{input.fd(), POLLIN, 0};
    const int ready = ::poll(&p, 1, 200);
    if (ready < 0 && errno == EINTR)
    {
      continue;
    }
    if (ready == 0)
    {
      continue;
    }
    // A network source connects again after a drop inside read_some.
    const ssize_t n = ready < 0 ? -1 : input.read_some(buffer, sizeof buffer);
    if (n < 0 && errno == EINTR)
    {
      continue;
    }
    if (n <= 0)
    {
      break; // the end of the stream (or an error reading it)
    }
    // Lines end at LF, CR or CR LF (a TruPulse with its line feed off sends CR only).
    hand_over(reader.feed_data(std::string_view(buffer, static_cast<std::size_t>(n))));
    link.publish(reader);
  }
  hand_over(reader.finish());
  link.publish(reader);
  queue.post([&shell, &end, counts = reader.counts()] {
    shell.stream_ended(counts);
    end.set();
  });
}

// The session rule of every command (ops::choose_session), and a new session 'survey' in a
// project that has none yet.
std::string default_session(const storage::Project& project)
{
  return project.sessions().empty() ? std::string("survey") : ops::choose_session(project, "").name;
}

void run_survey(const SurveyOptions& o)
{
  viz::ImageSize size;
  try
  {
    size = viz::parse_image_size(o.size, "--size");
  }
  catch (const ParseError& e)
  {
    throw UsageError(e.what());
  }
  if (o.input == "-")
  {
    throw UsageError("--input -: standard input is the shell's; give the stream as a file, FIFO or serial device");
  }
  (void)ops::ground_request(o.ground); // its usage errors first
  for (const std::string& raster : {o.ground.terrain, o.ground.imagery})
  {
    if (!raster.empty() && !std::filesystem::exists(raster))
    {
      throw Error(fmt::format("{}: no such file (expected a raster GDAL reads, e.g. a GeoTIFF)", raster));
    }
  }
  storage::Project project = ops::open_project(o.file, true);
  const std::string session = o.session.empty() ? default_session(project) : o.session;
  // The terrain and imagery under the window: the options' and the project's own; the options'
  // remembered by the project.
  const ops::GroundRequest ground = ops::project_ground_request(project, o.ground);
  ops::remember_ground(project, o.ground);
  if (!o.input.empty() && !is_net_url(o.input))
  {
    std::error_code ec;
    if (!std::filesystem::exists(o.input, ec))
    {
      throw Error(fmt::format("{}: no such file, FIFO or device (expected the stream for --input)", o.input));
    }
  }
  // The session's own sensor model when it exists; the options (or the paper's) for a new one.
  SensorModel model = ops::sensor_model_from(o.sensor);
  for (const storage::SessionInfo& s : project.sessions())
  {
    if (s.name == session)
    {
      if (ops::given(o.sensor) && ops::to_json(model) != ops::to_json(s.sensor_model))
      {
        throw UsageError(fmt::format("{}: session '{}' was imported with another sensor model (expected the same "
                                     "sensor options as before, or none to use the session's; `tnav sessions --json` "
                                     "shows it)",
          o.file, session));
      }
      model = s.sensor_model;
    }
  }
  // The team feed first: a bad URL or certificate is an error before the shell starts, and the
  // feed outlives the shell that gives it events.
  if (o.cot.empty() && (!o.cot_tls.cert.empty() || !o.cot_tls.key.empty() || !o.cot_tls.ca.empty() ||
                         !o.cot_tls.password.empty() || !o.cot_interface.empty()))
  {
    throw UsageError("--cot-cert, --cot-key, --cot-ca, --cot-password and --cot-interface go with --cot URL");
  }
  std::unique_ptr<ops::CotFeed> cot;
  if (!o.cot.empty())
  {
    cot = std::make_unique<ops::CotFeed>(ops::parse_cot_url(o.cot), o.cot_tls, o.cot_interface);
  }
  SurveyShell shell(std::move(project), session, model, o.input);
  shell.set_ground(ground);
  if (cot)
  {
    shell.set_cot_feed(cot.get());
  }
  StreamLink link;
  if (!o.input.empty())
  {
    shell.set_stream_link(&link);
  }
  if (!o.date.empty())
  {
    if (o.input.empty())
    {
      throw UsageError("--date: there is no stream to date (expected --input SOURCE too)");
    }
    try
    {
      shell.give_date(parse_date(o.date, "--date"));
    }
    catch (const ParseError& e)
    {
      throw UsageError(e.what());
    }
  }
  LineReader reader(LineReader::default_history(o.file));

  // The window, when there is a display and it is wanted.
  std::unique_ptr<viz::Viewer> viewer;
  std::unique_ptr<ViewerWindow> window;
  if (!o.no_window && viz::x_display_available())
  {
    try
    {
      viz::ViewerOptions options;
      options.size = size;
      const std::filesystem::path file(o.file);
      options.screenshot_dir = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
      options.screenshot_stem = file.stem().string();
      viz::SceneData empty;
      empty.session = session;
      viewer = std::make_unique<viz::Viewer>(std::move(empty), std::move(options));
      window = std::make_unique<ViewerWindow>(*viewer);
      shell.set_window(window.get());
      shell.refresh_window();
    }
    catch (const viz::RenderError& e)
    {
      std::cerr << "tnav: warning: no window (" << e.what() << "); the shell goes on without it\n";
      window.reset();
      viewer.reset();
    }
  }
  else if (!o.no_window && std::getenv("DISPLAY") != nullptr && *std::getenv("DISPLAY") != '\0')
  {
    std::cerr << fmt::format("tnav: warning: no window: the X display '{}' cannot be opened; the shell goes on "
                             "without it\n",
      std::getenv("DISPLAY"));
  }
  else if (!o.no_window && reader.interactive())
  {
    std::cerr << "tnav: note: no X display (DISPLAY), so no window; the shell goes on without it\n";
  }
  if (reader.interactive())
  {
    std::cout << fmt::format("tnav survey: session '{}' in {}{}{}; 'help' lists the commands\n", session, o.file,
      o.input.empty() ? "" : fmt::format(", stream {}", o.input), viewer ? ", window open" : "");
  }

  MainQueue queue;
  std::atomic<bool> quit{false};
  std::atomic<bool> stop_input{false};
  std::atomic<bool> input_open{false};
  StreamEnd stream_end;
  std::thread input_thread;
  if (!o.input.empty())
  {
    // Opened on the input thread: opening a FIFO waits until its writer opens it too.
    input_thread = std::thread([&] {
      try
      {
        DeviceInput input(o.input, o.baud);
        input_open = true;
        read_stream(input, o.input, queue, shell, stop_input, stream_end, link);
      }
      catch (const std::exception& e)
      {
        queue.post([&stream_end, what = std::string(e.what())] {
          std::cerr << "stream: error: " << what << std::endl;
          stream_end.set();
        });
      }
    });
  }
  std::thread shell_thread([&] {
    const std::string prompt = fmt::format("survey:{}> ", session);
    while (const std::optional<std::string> line = reader.read(prompt))
    {
      std::istringstream words(line->substr(0, line->find('#')));
      std::string first;
      std::string second;
      words >> first >> second;
      if (!o.input.empty() && first == "stream" && second == "wait")
      {
        stream_end.wait(); // its shots are on the queue before the end is
      }
      std::promise<bool> answered;
      std::future<bool> answer = answered.get_future();
      queue.post([&] { answered.set_value(shell.execute(*line)); });
      if (!answer.get())
      {
        break;
      }
    }
    quit = true;
    queue.post([] {});
  });

  if (viewer)
  {
    viewer->run(
      [&] {
        queue.drain();
        shell.refresh_window();
        return !quit.load();
      },
      kTickMs);
    // Destroyed on this thread, before the shell can ask anything of it again.
    queue.post([&] { shell.set_window(nullptr); });
    queue.drain();
    window.reset();
    viewer.reset();
    if (!quit.load())
    {
      std::cout << "window closed; the shell goes on without it\n" << std::flush;
    }
  }
  while (!quit.load())
  {
    queue.wait_and_drain(std::chrono::milliseconds(200));
  }
  shell_thread.join();
  stop_input = true;
  if (input_thread.joinable())
  {
    if (!input_open.load())
    {
      // A FIFO nobody has opened for writing yet: the input thread waits in open(); a writer that
      // comes and goes lets it through, to the end of the stream.
      const int fd = ::open(o.input.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
      if (fd >= 0)
      {
        ::close(fd);
      }
    }
    input_thread.join();
  }
  queue.drain(); // the stream's last shots are stored too
  window.reset();
  viewer.reset();
  if (cot)
  {
    const bool all = cot->flush(kCotFlushSeconds);
    const ops::CotFeed::Status c = cot->status();
    if (all)
    {
      std::cout << fmt::format("cot: {} event{} sent to {}\n", c.sent, c.sent == 1 ? "" : "s", cot->url()) << std::flush;
    }
    else
    {
      std::cerr << fmt::format("tnav: warning: cot: {} event{} not sent to {} within {:.0f} s ({} sent{})\n", c.waiting,
        c.waiting == 1 ? "" : "s", cot->url(), kCotFlushSeconds, c.sent,
        c.last_error.empty() ? std::string() : "; last error: " + c.last_error);
    }
  }
}

} // namespace

void add_survey(CLI::App& app)
{
  auto opts = std::make_shared<SurveyOptions>();
  CLI::App* cmd = app.add_subcommand("survey",
    "Survey interactively: a shell (line editing, history) that stores every shot at once, a live 3D window "
    "beside it, and optionally a device stream whose shots flow in live");
  cmd->add_option("FILE", opts->file, "The project file (*.gpkg; create it with tnav new)")->required();
  cmd->add_option("--session", opts->session,
       "Session to survey into (created at the first shot; default: the project's only session, or 'survey')")
    ->type_name("S");
  cmd->add_option("--input", opts->input,
       "A device stream (NMEA 0183 + TruPulse, see tnav nmea2csv): a file, a FIFO, a serial device, "
       "tcp://HOST:PORT, udp://[HOST:]PORT or gpsd://[HOST[:PORT]]")
    ->type_name("SOURCE");
  cmd->add_option("--date", opts->date,
       "The UTC date of the stream's first day, for a log without RMC sentences (an RMC's date wins once it "
       "comes; the shell's 'date' sets it too)")
    ->type_name("YYYY-MM-DD");
  cmd->add_option("--baud", opts->baud, "Baud rate of a serial --input (8N1, raw)")->type_name("N");
  cmd->add_flag("--no-window", opts->no_window, "The shell only (also without an X display)");
  cmd->add_option("--size", opts->size, "Window size in pixels (default 1024x768)")->type_name("WxH");
  cmd->add_option("--cot", opts->cot,
       fmt::format("Send each stored or updated target to a team as Cursor-on-Target, from a queue that never "
                   "holds up the shell: udp://HOST:PORT (multicast, as ATAK's mesh: {}), tcp://HOST:PORT or "
                   "tls://HOST:PORT (the events tnav cot-send sends)", ops::kDefaultCotUrl))
    ->type_name("URL");
  cmd->add_option("--cot-cert", opts->cot_tls.cert, "--cot tls: the client certificate, PEM (with --cot-key) or PKCS#12")
    ->type_name("PEM|P12");
  cmd->add_option("--cot-key", opts->cot_tls.key, "--cot tls: the client certificate's private key (PEM)")->type_name("PEM");
  cmd->add_option("--cot-ca", opts->cot_tls.ca, "--cot tls: the CA of the server's certificate (default: the system's)")
    ->type_name("PEM|P12");
  cmd->add_option("--cot-password", opts->cot_tls.password, "--cot tls: the password of the PKCS#12 files")->type_name("P");
  cmd->add_option("--cot-interface", opts->cot_interface, "--cot udp multicast: the IPv4 address of the interface to send on")
    ->type_name("ADDR");
  ops::add_ground_options(*cmd, opts->ground);
  ops::add_sensor_options(*cmd, opts->sensor);
  ops::add_display_options(*cmd);
  cmd->footer("\n" + SurveyShell::help_text());
  cmd->callback([opts] { run_survey(*opts); });
}

} // namespace tnav::app
