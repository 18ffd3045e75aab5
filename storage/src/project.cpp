#include <tnav/storage/project.hpp>

#include <tnav/core/shot.hpp>

#include "schema.hpp"
#include "sqlite.hpp"

#include <tnav/core/batch.hpp>
#include <tnav/core/geodesy.hpp>
#include <tnav/core/positioning.hpp>
#include <tnav/core/shot.hpp>
#include <tnav/core/uncertainty.hpp>
#include <tnav/storage/geometry.hpp>

#include <fmt/format.h>


#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <exception>
#include <map>
#include <memory>
#include <set>
#include <thread>

namespace tnav::storage
{

using detail::BatchInsert;
using detail::Connection;
using detail::Statement;
using detail::Transaction;

namespace
{

constexpr std::int64_t kGpkgApplicationId = 0x47504B47; // 'GPKG'
constexpr int kBusyTimeoutMs = 30000;

// What makes two observations the same: kind, name and the eight measured values.
struct ObservationKey
{
  std::string_view kind;
  std::string_view name;
  std::array<double, 8> values{};

  friend bool operator==(const ObservationKey&, const ObservationKey&) = default;
};

ObservationKey key_of(std::string_view kind, std::string_view name, const Observation& o)
{
  return {kind, name,
    {o.time, o.observer.lat, o.observer.lon, o.observer.h, o.attitude.heading, o.attitude.pitch, o.attitude.roll,
      o.range}};
}

// A 64-bit hash of a key; keys that are equal (0 and -0 included) hash alike.
std::uint64_t fingerprint(const ObservationKey& k) noexcept
{
  // The splitmix64 finalizer: every input bit reaches every output bit.
  const auto mix = [](std::uint64_t x) {
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  };
  std::uint64_t h = mix(std::hash<std::string_view>{}(k.name) ^ (std::hash<std::string_view>{}(k.kind) << 1));
  for (const double v : k.values)
  {
    h = mix(h ^ std::bit_cast<std::uint64_t>(v == 0 ? 0.0 : v));
  }
  return h;
}

Observation read_observation(const Statement& s, int first)
{
  Observation o;
  o.time = s.column_double(first);
  o.observer = {s.column_double(first + 1), s.column_double(first + 2), s.column_double(first + 3)};
  o.attitude = {s.column_double(first + 4), s.column_double(first + 5), s.column_double(first + 6)};
  o.range = s.column_double(first + 7);
  return o;
}

constexpr std::string_view kObservationColumns = "time, lat, lon, h, heading, pitch, roll, range";

std::string reported_column_list()
{
  std::string out;
  for (const std::string_view column : detail::kReportedSigmaColumns)
  {
    out += fmt::format("{}{}", out.empty() ? "" : ", ", column);
  }
  return out;
}

// The reported 1-sigmas in the columns from `first` on (NULL: NaN, nothing reported).
ShotSigma read_reported(const Statement& s, int first)
{
  const auto value = [&](int k) { return s.column_optional_double(first + k).value_or(std::nan("")); };
  return {value(0), value(1), value(2), value(3), value(4)};
}

Calibration read_calibration(const Statement& s, int first)
{
  Calibration c;
  c.heading_bias = s.column_double(first);
  c.pitch_bias = s.column_double(first + 1);
  c.range_scale = s.column_double(first + 2);
  c.observer_offset_enu = Vector3(s.column_double(first + 3), s.column_double(first + 4), s.column_double(first + 5));
  return c;
}

// Binds the PointZ blob of `g` (copied) to a Statement parameter or a BatchInsert column.
template <typename Target>
void bind_point(Target& s, int index, const Geodetic& g)
{
  const auto blob = point_z_blob(g);
  s.bind_blob(index, blob.data(), static_cast<int>(blob.size()));
}

// The uncertainty figures of one target (metres): CE90, LE90 and SEP (50 %).
using Figures = TargetFigures;

// The figures of each target under `model`: the covariance kernel, then the batch figures, on
// `threads` threads (0: every hardware thread).
void compute_figures(
  std::span<const Observation> corrected, std::span<Figures> figures, const SensorModel& model, unsigned threads = 0)
{
  const std::size_t n = corrected.size();
  if (n == 0)
  {
    return;
  }
  const BatchOptions batch{.threads = threads};
  // Columns: heading, pitch, range in; the six covariance entries; the three figures.
  std::vector<double> col(12 * n);
  const auto column = [&](std::size_t k) { return std::span(col.data() + k * n, n); };
  for (std::size_t i = 0; i < n; ++i)
  {
    col[i] = corrected[i].attitude.heading;
    col[n + i] = corrected[i].attitude.pitch;
    col[2 * n + i] = corrected[i].range;
  }
  ObservationColumns in;
  in.heading = column(0);
  in.pitch = column(1);
  in.range = column(2);
  const CovarianceColumns cov{column(3), column(4), column(5), column(6), column(7), column(8)};
  target_covariance(in, model, cov, batch);
  const FigureColumns out{column(9), column(10), column(11)};
  accuracy_figures(cov, out, batch);
  for (std::size_t i = 0; i < n; ++i)
  {
    figures[i] = {out.ce90[i], out.le90[i], out.sep50[i]};
  }
}

bool reported_anything(const ShotSigma& r)
{
  return std::isfinite(r.east) || std::isfinite(r.north) || std::isfinite(r.up) || std::isfinite(r.heading) ||
         std::isfinite(r.pitch);
}

// The figures of the shots whose stream reported 1-sigmas, each under its own model (core
// `shot_model`: the session's, with those in place of its random parts), one at a time.
void apply_reported(std::span<const Observation> corrected, std::span<const ShotSigma> reported,
  const SessionModels& models, bool calibrated, std::span<Figures> figures)
{
  for (std::size_t i = 0; i < reported.size() && i < corrected.size(); ++i)
  {
    if (reported_anything(reported[i]))
    {
      figures[i] = shot_figures({corrected[i], shot_model(models, reported[i], calibrated)});
    }
  }
}

// Targets and their figures, each under its model (core `shot_model`), through core's batch path
// (SIMD kernel, covariance kernel, batch figures) on every hardware thread; the shots that reported
// sigmas one at a time. What import, recompute and a raw listing give a shot.
void position_all(std::span<const Observation> corrected, std::span<const ShotSigma> reported,
  const SessionModels& models, bool calibrated, std::vector<TargetFix>& fixes, std::vector<Figures>& figures)
{
  fixes.resize(corrected.size());
  locate(corrected, std::span(fixes), BatchOptions{.threads = 0});
  figures.assign(corrected.size(), Figures{});
  compute_figures(corrected, figures, shot_model(models, ShotSigma{}, calibrated));
  apply_reported(corrected, reported, models, calibrated, figures);
}

// The targets of `sightings` (under `calibration` when there is one) and their figures under
// `model` (with the reported sigmas in place, when `uncertainty`), computed chunk by chunk on a
// worker thread while an import writes the rows that do not need them. `await(i)` returns when
// target i is done, computing chunks itself until then, so both threads work to the end. A chunk's
// memory is allocated by the thread that computes it. The destructor lets the worker finish its
// chunk and take no other.
class TargetChunks
{
public:
  static constexpr std::size_t kChunk = 2048;

  TargetChunks(std::span<const Sighting> sightings, const SessionModels& models, std::span<const ShotSigma> reported,
    bool uncertainty)
    : sightings_(sightings)
    , models_(models)
    , calibrated_(shot_is_calibrated(models, false))
    , model_(shot_model(models, ShotSigma{}, calibrated_))
    , reported_(reported)
    , uncertainty_(uncertainty)
    , chunks_((sightings.size() + kChunk - 1) / kChunk)
    , chunk_(std::make_unique<Chunk[]>(chunks_))
    , worker_([this] {
      while (claim())
      {
      }
    })
  {
  }
  ~TargetChunks() { next_.store(chunks_); }
  TargetChunks(const TargetChunks&) = delete;
  TargetChunks& operator=(const TargetChunks&) = delete;

  /// Waits for target i; rethrows what computing its chunk threw.
  void await(std::size_t i)
  {
    Chunk& chunk = chunk_[i / kChunk];
    while (chunk.state.load(std::memory_order_acquire) == kPending)
    {
      if (!claim())
      {
        chunk.state.wait(kPending, std::memory_order_acquire);
      }
    }
    if (chunk.state.load(std::memory_order_acquire) == kFailed)
    {
      std::rethrow_exception(chunk.error);
    }
  }
  /// Target i and its figures (zero without uncertainty), once `await(i)` returned.
  [[nodiscard]] const TargetFix& fix(std::size_t i) const { return chunk_[i / kChunk].fixes[i % kChunk]; }
  [[nodiscard]] const Figures& figures(std::size_t i) const { return chunk_[i / kChunk].figures[i % kChunk]; }

private:
  static constexpr int kPending = 0;
  static constexpr int kDone = 1;
  static constexpr int kFailed = 2;

  struct Chunk
  {
    std::vector<TargetFix> fixes;
    std::vector<Figures> figures;
    std::exception_ptr error;
    std::atomic<int> state{kPending};
  };

  // Computes the next chunk no thread has taken; false when none is left.
  bool claim()
  {
    const std::size_t c = next_.fetch_add(1);
    if (c >= chunks_)
    {
      return false;
    }
    const std::size_t begin = c * kChunk;
    const std::size_t m = std::min(kChunk, sightings_.size() - begin);
    Chunk& chunk = chunk_[c];
    int state = kDone;
    try
    {
      std::vector<Observation> in(m);
      for (std::size_t k = 0; k < m; ++k)
      {
        const Observation& raw = sightings_[begin + k].observation;
        in[k] = corrected_observation(models_, raw, calibrated_);
      }
      chunk.fixes.resize(m);
      locate(in, std::span(chunk.fixes), BatchOptions{.threads = 1});
      chunk.figures.resize(m);
      if (uncertainty_)
      {
        compute_figures(in, chunk.figures, model_, 1);
        if (begin < reported_.size())
        {
          apply_reported(
            in, reported_.subspan(begin, std::min(m, reported_.size() - begin)), models_, calibrated_, chunk.figures);
        }
      }
    }
    catch (...)
    {
      chunk.error = std::current_exception();
      state = kFailed;
    }
    chunk.state.store(state, std::memory_order_release);
    chunk.state.notify_all();
    return true;
  }

  std::span<const Sighting> sightings_;
  SessionModels models_;
  bool calibrated_;
  SensorModel model_; // of a shot that reported nothing
  std::span<const ShotSigma> reported_;
  bool uncertainty_;
  std::size_t chunks_;
  std::unique_ptr<Chunk[]> chunk_;
  std::atomic<std::size_t> next_{0};
  std::jthread worker_; // last: it starts once the rest is built, and is joined first
};

std::array<double, 14> read_sensor_values(const Statement& s, int first)
{
  std::array<double, 14> v{};
  for (std::size_t i = 0; i < v.size(); ++i)
  {
    v[i] = s.column_double(first + static_cast<int>(i));
  }
  return v;
}

} // namespace

struct Project::Impl
{
  Connection db;
  std::filesystem::path file;
  int schema = 0;
  bool read_only = false;

  Impl(const std::filesystem::path& path, int flags, bool ro)
    : db(path.string(), flags)
    , file(path)
    , read_only(ro)
  {
    sqlite3_busy_timeout(db.handle(), kBusyTimeoutMs);
    detail::register_sql_functions(db);
    db.exec("PRAGMA foreign_keys = ON", "enabling foreign keys");
    // SQLite's default page cache (2 MiB): a larger one kept an import from spilling to the file
    // (and so from taking the exclusive lock) before its commit, but made it slower (the pages of
    // a small cache stay in memory already touched: 1.2x for 2e5 observations, tnav_bench_import),
    // and readers wait through the busy timeout either way.
  }

  void set_write_pragmas()
  {
    // Rollback journal, fully synced: a crash at any moment leaves the old or the new state, and a
    // closed project is one self-contained file (no -wal/-shm beside it). See docs/user-guide.md.
    db.exec("PRAGMA journal_mode = DELETE; PRAGMA synchronous = FULL", "setting the journal mode");
  }

  [[nodiscard]] std::string where() const { return file.string(); }

  [[nodiscard]] std::int64_t session_id(const std::string& name) const
  {
    Statement s = db.prepare("SELECT id FROM sessions WHERE name = ?");
    s.bind(1, name);
    if (s.step())
    {
      return s.column_int(0);
    }
    std::string names;
    Statement all = db.prepare("SELECT name FROM sessions ORDER BY id");
    while (all.step())
    {
      names += (names.empty() ? "'" : ", '") + all.column_text(0) + "'";
    }
    throw StorageError(fmt::format("{}: no session named '{}' (expected one of: {})", where(), name,
      names.empty() ? "none, the project has no sessions yet" : names));
  }

  [[nodiscard]] Geodetic session_origin(std::int64_t id) const
  {
    Statement s = db.prepare("SELECT origin_lat, origin_lon, origin_h FROM sessions WHERE id = ?");
    s.bind(1, id);
    s.step();
    return {s.column_double(0), s.column_double(1), s.column_double(2)};
  }

  [[nodiscard]] std::optional<std::pair<std::int64_t, Calibration>> active(std::int64_t session) const
  {
    Statement s = db.prepare("SELECT id, heading_bias_deg, pitch_bias_deg, range_scale, offset_e_m, offset_n_m, "
                             "offset_u_m FROM calibrations WHERE session_id = ? AND active ORDER BY id DESC LIMIT 1");
    s.bind(1, session);
    if (s.step())
    {
      return std::pair{s.column_int(0), read_calibration(s, 1)};
    }
    return std::nullopt;
  }

  // The sensor model of a session (the paper's before schema 3 or when a column is NULL).
  [[nodiscard]] SensorModel session_model(std::int64_t id) const
  {
    if (schema < 3)
    {
      return SensorModel::paper();
    }
    Statement s = db.prepare(fmt::format("SELECT {}, {} IS NULL FROM sessions WHERE id = ?",
      detail::sensor_column_list(), fmt::format("coalesce({})", detail::sensor_column_list())));
    s.bind(1, id);
    if (!s.step() || s.column_int(14) != 0)
    {
      return SensorModel::paper();
    }
    return detail::sensor_model_of(read_sensor_values(s, 0));
  }

  // The model after the calibration `id`, if it was stored with one.
  [[nodiscard]] std::optional<SensorModel> calibration_model(std::int64_t id) const
  {
    if (schema < 3)
    {
      return std::nullopt;
    }
    Statement s = db.prepare(fmt::format("SELECT {}, {} IS NULL FROM calibrations WHERE id = ?",
      detail::sensor_column_list(), fmt::format("coalesce({})", detail::sensor_column_list())));
    s.bind(1, id);
    if (!s.step() || s.column_int(14) != 0)
    {
      return std::nullopt;
    }
    return detail::sensor_model_of(read_sensor_values(s, 0));
  }

  // What holds for the shots of a session: its model, its active calibration and the model after it.
  [[nodiscard]] SessionModels session_models(std::int64_t session, const std::optional<std::pair<std::int64_t, Calibration>>& cal) const
  {
    SessionModels m;
    m.imported = session_model(session);
    if (cal)
    {
      m.calibration = cal->second;
      m.calibrated = calibration_model(cal->first);
    }
    return m;
  }

  // The target rows `where` selects (a WHERE clause on `targets t` with at most one parameter,
  // `key`), in observation order, each with its derived shot; `raw` as Project::targets.
  [[nodiscard]] std::vector<TargetRow> target_rows(
    std::string_view where, std::optional<std::int64_t> key, bool raw) const;

  void check_writable() const
  {
    if (read_only)
    {
      throw StorageError(fmt::format("{}: the project is open read-only (expected a read-write open)", where()));
    }
  }

  std::int64_t recompute(std::int64_t session)
  {
    const auto cal = active(session);
    const SessionModels models = session_models(session, cal);
    const bool calibrated = shot_is_calibrated(models, false);
    const LocalFrame frame(session_origin(session));
    const bool with_reported = schema >= 4;
    Statement read = db.prepare(fmt::format(
      "SELECT id, {}{} FROM observations WHERE session_id = ? AND kind = 'target' ORDER BY id", kObservationColumns,
      with_reported ? ", " + reported_column_list() : std::string()));
    read.bind(1, session);
    std::vector<std::int64_t> ids;
    std::vector<Observation> obs;
    std::vector<ShotSigma> reported;
    while (read.step())
    {
      ids.push_back(read.column_int(0));
      obs.push_back(corrected_observation(models, read_observation(read, 1), calibrated));
      if (with_reported)
      {
        reported.push_back(read_reported(read, 9));
      }
    }
    std::vector<TargetFix> fixes;
    std::vector<Figures> figures;
    position_all(obs, reported, models, calibrated, fixes, figures);
    // Schema 1 (only tests write to it: a read-write open migrates) has no uncertainty columns.
    const bool with_figures = schema >= 2;
    Statement update = db.prepare(with_figures
                                    ? "UPDATE targets SET geom = ?, lat = ?, lon = ?, h = ?, e = ?, n = ?, u = ?, "
                                      "calibrated = ?, calibration_id = ?, ce90 = ?, le90 = ?, sep = ? "
                                      "WHERE observation_id = ?"
                                    : "UPDATE targets SET geom = ?, lat = ?, lon = ?, h = ?, e = ?, n = ?, u = ?, "
                                      "calibrated = ?, calibration_id = ? WHERE observation_id = ?");
    for (std::size_t i = 0; i < ids.size(); ++i)
    {
      const TargetFix& f = fixes[i];
      const Vector3 enu = frame.enu_from_ecef(f.ecef);
      bind_point(update, 1, f.geodetic);
      update.bind(2, f.geodetic.lat).bind(3, f.geodetic.lon).bind(4, f.geodetic.h);
      update.bind(5, enu.x()).bind(6, enu.y()).bind(7, enu.z());
      update.bind(8, cal ? 1 : 0);
      if (cal)
      {
        update.bind(9, cal->first);
      }
      else
      {
        update.bind_null(9);
      }
      if (with_figures)
      {
        update.bind(10, figures[i].ce90).bind(11, figures[i].le90).bind(12, figures[i].sep50);
      }
      update.bind(with_figures ? 13 : 10, ids[i]);
      update.run();
    }
    detail::touch_contents(db, "targets");
    return static_cast<std::int64_t>(ids.size());
  }
};

Project::Project(std::unique_ptr<Impl> impl)
  : impl_(std::move(impl))
{
}

Project::~Project() = default;
Project::Project(Project&&) noexcept = default;
Project& Project::operator=(Project&&) noexcept = default;

const std::filesystem::path& Project::file() const
{
  return impl_->file;
}

int Project::schema_version() const
{
  return impl_->schema;
}

Project Project::create(const std::filesystem::path& file, const CreateOptions& options)
{
  if (options.schema_version < 1 || options.schema_version > kSchemaVersion)
  {
    throw StorageError(fmt::format("{}: cannot create schema version {} (expected 1 to {})", file.string(),
      options.schema_version, kSchemaVersion));
  }
  std::error_code ec;
  if (std::filesystem::exists(file, ec))
  {
    throw StorageError(fmt::format("{}: the file already exists (expected a new file name)", file.string()));
  }
  auto impl = std::make_unique<Impl>(file, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, false);
  try
  {
    Connection& db = impl->db;
    db.exec(fmt::format("PRAGMA application_id = {}; PRAGMA user_version = 10300", kGpkgApplicationId),
      "writing the GeoPackage header");
    impl->set_write_pragmas();
    Transaction tx(db);
    detail::migrate(db, 0, options.schema_version);
    db.prepare("INSERT INTO app_meta (key, value) VALUES ('name', ?)").bind(1, options.name).run();
    tx.commit();
    impl->schema = options.schema_version;
  }
  catch (...)
  {
    impl.reset();
    std::filesystem::remove(file, ec);
    throw;
  }
  return Project(std::move(impl));
}

Project Project::open(const std::filesystem::path& file, OpenMode mode)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
  {
    throw StorageError(fmt::format("{}: no such project file (expected an existing *.gpkg made by 'tnav new')",
      file.string()));
  }
  const bool ro = mode == OpenMode::read_only;
  const std::filesystem::path journal = file.string() + "-journal";
  if (ro && std::filesystem::file_size(journal, ec) > 0 && !ec)
  {
    // A crash left a journal: a read-only connection cannot roll it back (SQLITE_READONLY_ROLLBACK),
    // so a read-write one does it first, when the file may be written. Its first read rolls back.
    try
    {
      const Impl recover(file, SQLITE_OPEN_READWRITE | SQLITE_OPEN_NOMUTEX, false);
      (void)recover.db.query_int("SELECT count(*) FROM sqlite_master");
    }
    catch (const StorageError&)
    {
      // Not writable: the read-only open below reports it.
    }
  }
  // One thread at a time uses a Project (see its contract), so SQLite's per-call mutex is not needed.
  auto impl = std::make_unique<Impl>(file, (ro ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE) | SQLITE_OPEN_NOMUTEX, ro);
  Connection& db = impl->db;
  const std::string name = file.string();
  // The first read is where a file that is not SQLite shows.
  const auto application_id = db.query_int("PRAGMA application_id");
  if (application_id.value_or(0) != kGpkgApplicationId)
  {
    throw StorageError(fmt::format("{}: not a tnav project (application_id is 0x{:08X}, expected 0x47504B47, a "
                                   "GeoPackage made by 'tnav new')",
      name, static_cast<std::uint32_t>(application_id.value_or(0))));
  }
  const auto user_version = db.query_int("PRAGMA user_version").value_or(0);
  if (user_version < 10200 || user_version >= 10400)
  {
    throw StorageError(fmt::format(
      "{}: GeoPackage version {} is not supported (expected 1.2 or 1.3, user_version 102xx or 103xx)", name,
      user_version));
  }
  const bool has_meta = db.query_int("SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'app_meta'")
                          .value_or(0) == 1;
  const auto version_text =
    has_meta ? db.query_text("SELECT value FROM app_meta WHERE key = 'schema_version'") : std::nullopt;
  const auto application = has_meta ? db.query_text("SELECT value FROM app_meta WHERE key = 'application'") : std::nullopt;
  int version = 0;
  if (version_text)
  {
    const auto [p, e] = std::from_chars(version_text->data(), version_text->data() + version_text->size(), version);
    if (e != std::errc{} || p != version_text->data() + version_text->size())
    {
      version = 0;
    }
  }
  if (!has_meta || application != "tnav" || version < 1)
  {
    throw StorageError(fmt::format("{}: a GeoPackage, but not a tnav project (expected an app_meta table with "
                                   "application 'tnav' and a schema_version, as 'tnav new' writes)",
      name));
  }
  if (version > kSchemaVersion)
  {
    throw StorageError(fmt::format("{}: made by a newer tnav (project schema {}, this tnav reads up to {}; "
                                   "expected a file from this or an older version)",
      name, version, kSchemaVersion));
  }
  const auto quick = db.query_text("PRAGMA quick_check");
  if (quick != "ok")
  {
    throw StorageError(fmt::format("{}: the file is damaged (PRAGMA quick_check: {})", name, quick.value_or("?")));
  }
  if (!ro)
  {
    if (sqlite3_db_readonly(db.handle(), "main") == 1)
    {
      throw StorageError(fmt::format("{}: the file is read-only (expected a writable project file; check its "
                                     "permissions)",
        name));
    }
    impl->set_write_pragmas();
    if (version < kSchemaVersion)
    {
      // A copy of the old file first, so a failed migration loses nothing; removed on success.
      const std::filesystem::path backup = file.string() + fmt::format(".schema{}.bak", version);
      std::filesystem::remove(backup, ec);
      db.prepare("VACUUM INTO ?").bind(1, backup.string()).run();
      Transaction tx(db);
      const int now = std::stoi(db.query_text("SELECT value FROM app_meta WHERE key = 'schema_version'").value_or("0"));
      if (now < kSchemaVersion)
      {
        detail::migrate(db, now, kSchemaVersion);
        // Derived data is recomputed, so the columns a migration adds are filled.
        impl->schema = kSchemaVersion;
        Statement ids = db.prepare("SELECT id FROM sessions ORDER BY id");
        while (ids.step())
        {
          impl->recompute(ids.column_int(0));
        }
      }
      tx.commit();
      std::filesystem::remove(backup, ec);
      version = kSchemaVersion;
    }
  }
  impl->schema = version;
  return Project(std::move(impl));
}

ImportResult Project::import(
  std::span<const Sighting> sightings, std::span<const ReferencePoint> references, const ImportOptions& options)
{
  Impl& p = *impl_;
  p.check_writable();
  const std::string source = options.source.empty() ? std::string("(observations)") : options.source;
  const std::string ref_source =
    options.references_source.empty() ? std::string("(references)") : options.references_source;
  if (options.session.empty())
  {
    throw UsageError("the session name is empty (expected a name for the session)");
  }
  if (sightings.empty() && references.empty())
  {
    throw ParseError(fmt::format("{}: no observations (expected at least one row after the header)", source));
  }
  if (!options.reported.empty() && options.reported.size() != sightings.size())
  {
    throw std::invalid_argument(fmt::format("Project::import: {} reported sigmas for {} sightings (expected none or "
                                            "one per sighting)",
      options.reported.size(), sightings.size()));
  }
  for (std::size_t i = 0; i < options.reported.size(); ++i)
  {
    const ShotSigma& r = options.reported[i];
    for (const double v : {r.east, r.north, r.up, r.heading, r.pitch})
    {
      if (v < 0 || std::isinf(v))
      {
        throw ParseError(fmt::format("{}:{}: a reported 1-sigma of {} (expected a finite value >= 0, or none)", source,
          sightings[i].line, v));
      }
    }
  }
  for (const Sighting& s : sightings)
  {
    try
    {
      validate(s.observation);
    }
    catch (const ParseError& e)
    {
      throw ParseError(fmt::format("{}:{}: column {}", source, s.line, e.what()));
    }
  }

  Connection& db = p.db;
  Transaction tx(db);
  ImportResult result;

  // The session, created with its frame at the first observer position.
  {
    Statement find = db.prepare("SELECT id FROM sessions WHERE name = ?");
    find.bind(1, options.session);
    if (find.step())
    {
      result.session_id = find.column_int(0);
      if (options.sensor_model &&
          detail::sensor_values(*options.sensor_model) != detail::sensor_values(p.session_model(result.session_id)))
      {
        throw UsageError(fmt::format("{}: session '{}' was imported with another sensor model (expected the same "
                                     "sensor options as before, or none to use the session's; `tnav sessions --json` "
                                     "shows it)",
          p.where(), options.session));
      }
      // A session made by reference points alone has its frame at the first of them until it
      // has an observation: the frame is at the first observer position.
      if (!sightings.empty())
      {
        Statement any = db.prepare("SELECT 1 FROM observations WHERE session_id = ? LIMIT 1");
        any.bind(1, result.session_id);
        if (!any.step())
        {
          const Geodetic& origin = sightings.front().observation.observer;
          db.prepare("UPDATE sessions SET origin_lat = ?, origin_lon = ?, origin_h = ? WHERE id = ?")
            .bind(1, origin.lat)
            .bind(2, origin.lon)
            .bind(3, origin.h)
            .bind(4, result.session_id)
            .run();
        }
      }
    }
    else
    {
      const Geodetic origin = !sightings.empty() ? sightings.front().observation.observer : references.front().position;
      if (p.schema >= 3)
      {
        Statement insert = db.prepare(fmt::format("INSERT INTO sessions (name, origin_lat, origin_lon, origin_h, {}) "
                                                  "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
          detail::sensor_column_list()));
        insert.bind(1, options.session).bind(2, origin.lat).bind(3, origin.lon).bind(4, origin.h);
        const auto values = detail::sensor_values(options.sensor_model.value_or(SensorModel::paper()));
        for (std::size_t i = 0; i < values.size(); ++i)
        {
          insert.bind(5 + static_cast<int>(i), values[i]);
        }
        insert.run();
      }
      else
      {
        db.prepare("INSERT INTO sessions (name, origin_lat, origin_lon, origin_h) VALUES (?, ?, ?, ?)")
          .bind(1, options.session)
          .bind(2, origin.lat)
          .bind(3, origin.lon)
          .bind(4, origin.h)
          .run();
      }
      result.session_id = db.last_insert_rowid();
      result.created_session = true;
    }
  }
  const std::int64_t session = result.session_id;

  // The targets, positioned with the session's active calibration, and their figures under its
  // (calibrated) model, computed on a worker thread from here on while this one checks the input
  // and writes the observations and observer positions.
  const auto cal = p.active(session);
  const LocalFrame frame(p.session_origin(session));
  TargetChunks computed(sightings, p.session_models(session, cal), options.reported, options.uncertainty);

  detail::Bounds target_bounds;
  detail::Bounds observer_bounds;
  detail::Bounds reference_bounds;
  // Reference points: new ones are added; one already in the session must be identical.
  std::set<std::string> reference_names;
  {
    Statement s = db.prepare("SELECT name FROM reference_points WHERE session_id = ?");
    s.bind(1, session);
    while (s.step())
    {
      reference_names.insert(s.column_text(0));
    }
  }
  {
    Statement existing = db.prepare("SELECT lat, lon, h, sigma_m FROM reference_points WHERE session_id = ? AND name = ?");
    Statement insert = db.prepare("INSERT INTO reference_points (geom, session_id, name, session, lat, lon, h, sigma_m) "
                                  "VALUES (?, ?, ?, ?, ?, ?, ?, ?)");
    for (const ReferencePoint& r : references)
    {
      existing.bind(1, session).bind(2, r.name);
      if (existing.step())
      {
        const bool same = existing.column_double(0) == r.position.lat && existing.column_double(1) == r.position.lon &&
                          existing.column_double(2) == r.position.h && existing.column_double(3) == r.sigma;
        existing.reset();
        if (!same)
        {
          throw ParseError(fmt::format("{}: reference point '{}' is already in session '{}' at another position "
                                       "(expected the same lat, lon, h and sigma, or a new name)",
            ref_source, r.name, options.session));
        }
        continue;
      }
      existing.reset();
      reference_bounds.add(r.position.lon, r.position.lat);
      bind_point(insert, 1, r.position);
      insert.bind(2, session).bind(3, r.name).bind(4, options.session);
      insert.bind(5, r.position.lat).bind(6, r.position.lon).bind(7, r.position.h).bind(8, r.sigma);
      insert.run();
      reference_names.insert(r.name);
      ++result.references;
    }
  }

  // A name is a target's or a reference point's, never both.
  for (const Sighting& s : sightings)
  {
    if (s.kind == SightingKind::target && reference_names.contains(s.name))
    {
      throw ParseError(fmt::format("{}:{}: column name: '{}' is the name of a reference point of session '{}' "
                                   "(expected a target name that no reference point uses)",
        source, s.line, s.name, options.session));
    }
  }
  // The session's and this input's target names, read only when a reference is sighted.
  if (std::ranges::any_of(sightings, [](const Sighting& s) { return s.kind == SightingKind::reference; }))
  {
    std::set<std::string, std::less<>> target_names;
    Statement names = db.prepare("SELECT DISTINCT name FROM observations WHERE session_id = ? AND kind = 'target'");
    names.bind(1, session);
    while (names.step())
    {
      target_names.insert(names.column_text(0));
    }
    for (const Sighting& s : sightings)
    {
      if (s.kind == SightingKind::target)
      {
        target_names.insert(s.name);
      }
    }
    for (const Sighting& s : sightings)
    {
      if (s.kind == SightingKind::reference && target_names.contains(s.name))
      {
        throw ParseError(fmt::format("{}:{}: column name: reference sighting '{}' uses the name of a target of "
                                     "session '{}' (expected a reference point name that no target uses)",
          source, s.line, s.name, options.session));
      }
    }
  }

  // Duplicates: the same measured values as an observation already in the session or earlier in
  // this input.
  if (!options.allow_duplicates)
  {
    // The session's observations, then this input's, in that order: an observation repeats the
    // first one before it with the same key. Sorting the keys' hashes finds them without a hash
    // table of every key.
    struct Earlier
    {
      std::string kind;
      std::string name;
      Observation observation;
      std::size_t source = 0; // an index into `sources`
      std::int64_t line = 0;
    };
    std::vector<std::string> sources{source};
    std::map<std::string, std::size_t> source_index{{source, 0}};
    std::vector<Earlier> earlier;
    Statement s = db.prepare(
      fmt::format("SELECT kind, name, {}, source, line FROM observations WHERE session_id = ?", kObservationColumns));
    s.bind(1, session);
    while (s.step())
    {
      const auto [it, fresh] = source_index.emplace(s.column_text(10), sources.size());
      if (fresh)
      {
        sources.push_back(it->first);
      }
      earlier.push_back({s.column_text(0), s.column_text(1), read_observation(s, 2), it->second, s.column_int(11)});
    }
    const std::size_t m = earlier.size();
    const auto key_at = [&](std::size_t i) {
      if (i < m)
      {
        return key_of(earlier[i].kind, earlier[i].name, earlier[i].observation);
      }
      const Sighting& sg = sightings[i - m];
      return key_of(to_string(sg.kind), sg.name, sg.observation);
    };
    std::vector<std::pair<std::uint64_t, std::size_t>> order(m + sightings.size());
    for (std::size_t i = 0; i < order.size(); ++i)
    {
      order[i] = {fingerprint(key_at(i)), i};
    }
    std::sort(order.begin(), order.end());
    // The first sighting of this input that repeats an observation, and the first it repeats.
    std::optional<std::pair<std::size_t, std::size_t>> repeat;
    for (std::size_t a = 0; a < order.size();)
    {
      std::size_t b = a + 1;
      while (b < order.size() && order[b].first == order[a].first)
      {
        ++b;
      }
      for (std::size_t j = a + 1; j < b; ++j)
      {
        if (order[j].second < m)
        {
          continue; // the session's own repeats (imported with --allow-duplicates)
        }
        for (std::size_t k = a; k < j; ++k)
        {
          if (key_at(order[k].second) == key_at(order[j].second))
          {
            if (!repeat || order[j].second < repeat->first)
            {
              repeat = {order[j].second, order[k].second};
            }
            break;
          }
        }
      }
      a = b;
    }
    if (repeat)
    {
      const Sighting& sg = sightings[repeat->first - m];
      const std::size_t first = repeat->second;
      throw ParseError(fmt::format("{}:{}: the observation of '{}' at time {} repeats {} line {} of session '{}' "
                                   "(expected each observation once; --allow-duplicates imports it anyway)",
        source, sg.line, sg.name, format_time_iso8601(sg.observation.time),
        first < m ? sources[earlier[first].source] : source,
        first < m ? earlier[first].line : static_cast<std::int64_t>(sightings[first - m].line), options.session));
    }
  }

  // Observations take explicit ids (this transaction holds the write lock) so that the observer
  // positions and targets can refer to them without reading each one back. Rows go in 32 to a
  // statement (BatchInsert). Text outlives each batch: the sightings, `times` and `source`.
  const bool with_reported = p.schema >= 4;
  const std::int64_t first_id = db.query_int("SELECT coalesce(max(id), 0) + 1 FROM observations").value_or(1);
  BatchInsert obs(db,
    with_reported ? fmt::format("INSERT INTO observations (id, session_id, kind, name, time, lat, lon, h, heading, "
                                "pitch, roll, range, source, line, {})",
                      reported_column_list())
                  : std::string("INSERT INTO observations (id, session_id, kind, name, time, lat, lon, h, heading, "
                                "pitch, roll, range, source, line)"),
    with_reported ? 19 : 14, sightings.size());
  BatchInsert observer(db,
    "INSERT INTO observer_positions (geom, session_id, observation_id, session, sighted, time, lat, lon, h, heading, "
    "pitch)",
    11, sightings.size());
  std::vector<std::string> times(sightings.size());
  for (std::size_t i = 0; i < sightings.size(); ++i)
  {
    const Sighting& s = sightings[i];
    const Observation& o = s.observation;
    const auto id = first_id + static_cast<std::int64_t>(i);
    times[i] = format_time_iso8601(o.time);
    obs.bind(1, id).bind(2, session).bind_static(3, to_string(s.kind)).bind_static(4, s.name).bind(5, o.time);
    obs.bind(6, o.observer.lat).bind(7, o.observer.lon).bind(8, o.observer.h);
    obs.bind(9, o.attitude.heading).bind(10, o.attitude.pitch).bind(11, o.attitude.roll).bind(12, o.range);
    obs.bind_static(13, source).bind(14, static_cast<std::int64_t>(s.line));
    if (with_reported)
    {
      const ShotSigma r = i < options.reported.size() ? options.reported[i] : ShotSigma{};
      const auto bind_sigma = [&obs](int column, double v) {
        if (std::isfinite(v))
        {
          obs.bind(column, v);
        }
        else
        {
          obs.bind_null(column);
        }
      };
      bind_sigma(15, r.east);
      bind_sigma(16, r.north);
      bind_sigma(17, r.up);
      bind_sigma(18, r.heading);
      bind_sigma(19, r.pitch);
    }
    obs.next();

    observer_bounds.add(o.observer.lon, o.observer.lat);
    bind_point(observer, 1, o.observer);
    observer.bind(2, session).bind(3, id).bind_static(4, options.session).bind_static(5, s.name);
    observer.bind_static(6, times[i]);
    observer.bind(7, o.observer.lat).bind(8, o.observer.lon).bind(9, o.observer.h);
    observer.bind(10, o.attitude.heading).bind(11, o.attitude.pitch);
    observer.next();
    ++result.observations;
  }

  // Schema 1 (only tests write to it: a read-write open migrates) has no uncertainty columns.
  const auto target_count = static_cast<std::size_t>(std::count_if(
    sightings.begin(), sightings.end(), [](const Sighting& s) { return s.kind == SightingKind::target; }));
  BatchInsert target(db,
    p.schema >= 2 ? "INSERT INTO targets (geom, session_id, observation_id, name, session, time, lat, lon, h, e, n, u, "
                    "calibrated, calibration_id, ce90, le90, sep)"
                  : "INSERT INTO targets (geom, session_id, observation_id, name, session, time, lat, lon, h, e, n, u, "
                    "calibrated, calibration_id)",
    p.schema >= 2 ? 17 : 14, target_count);
  for (std::size_t i = 0; i < sightings.size(); ++i)
  {
    const Sighting& s = sightings[i];
    if (s.kind == SightingKind::target)
    {
      computed.await(i);
      const TargetFix& f = computed.fix(i);
      const Vector3 enu = frame.enu_from_ecef(f.ecef);
      target_bounds.add(f.geodetic.lon, f.geodetic.lat);
      bind_point(target, 1, f.geodetic);
      target.bind(2, session).bind(3, first_id + static_cast<std::int64_t>(i)).bind_static(4, s.name);
      target.bind_static(5, options.session).bind_static(6, times[i]);
      target.bind(7, f.geodetic.lat).bind(8, f.geodetic.lon).bind(9, f.geodetic.h);
      target.bind(10, enu.x()).bind(11, enu.y()).bind(12, enu.z());
      target.bind(13, cal ? 1 : 0);
      if (cal)
      {
        target.bind(14, cal->first);
      }
      else
      {
        target.bind_null(14);
      }
      if (p.schema >= 2 && options.uncertainty)
      {
        const Figures& figures = computed.figures(i);
        target.bind(15, figures.ce90).bind(16, figures.le90).bind(17, figures.sep50);
      }
      else if (p.schema >= 2)
      {
        target.bind_null(15).bind_null(16).bind_null(17);
      }
      target.next();
      ++result.targets;
    }
  }
  // The layers' extents grow by the rows added (no scan of the tables).
  detail::touch_contents_added(db, "targets", target_bounds);
  detail::touch_contents_added(db, "observer_positions", observer_bounds);
  detail::touch_contents_added(db, "reference_points", reference_bounds);
  detail::touch_contents(db, "observations");
  detail::touch_contents(db, "sessions");
  tx.commit();
  return result;
}

std::vector<SessionInfo> Project::sessions() const
{
  Connection& db = impl_->db;
  Transaction tx(db, Transaction::Kind::deferred);
  Statement s = db.prepare(
    "SELECT s.id, s.name, s.created, s.origin_lat, s.origin_lon, s.origin_h, "
    "(SELECT count(*) FROM observations o WHERE o.session_id = s.id), "
    "(SELECT count(*) FROM targets t WHERE t.session_id = s.id), "
    "(SELECT count(*) FROM reference_points r WHERE r.session_id = s.id), "
    "(SELECT method FROM calibrations c WHERE c.session_id = s.id AND c.active ORDER BY c.id DESC LIMIT 1), "
    "(SELECT id FROM calibrations c WHERE c.session_id = s.id AND c.active ORDER BY c.id DESC LIMIT 1) "
    "FROM sessions s ORDER BY s.id");
  std::vector<SessionInfo> out;
  while (s.step())
  {
    SessionInfo i;
    i.id = s.column_int(0);
    i.name = s.column_text(1);
    i.created = s.column_text(2);
    i.origin = {s.column_double(3), s.column_double(4), s.column_double(5)};
    i.observations = s.column_int(6);
    i.targets = s.column_int(7);
    i.references = s.column_int(8);
    if (!s.is_null(9))
    {
      i.calibration = s.column_text(9);
    }
    i.sensor_model = impl_->session_model(i.id);
    if (!s.is_null(10))
    {
      i.calibrated_model = impl_->calibration_model(s.column_int(10));
    }
    out.push_back(std::move(i));
  }
  tx.commit();
  return out;
}

SessionInfo Project::session(const std::string& name) const
{
  const std::int64_t id = impl_->session_id(name);
  for (SessionInfo& s : sessions())
  {
    if (s.id == id)
    {
      return s;
    }
  }
  throw StorageError(fmt::format("{}: session '{}' vanished while it was read", impl_->where(), name));
}

std::vector<TargetRow> Project::targets(const std::optional<std::string>& session, bool raw) const
{
  Transaction tx(impl_->db, Transaction::Kind::deferred);
  const std::optional<std::int64_t> id = session ? std::optional(impl_->session_id(*session)) : std::nullopt;
  std::vector<TargetRow> out = impl_->target_rows(id ? "WHERE t.session_id = ?" : "", id, raw);
  tx.commit();
  return out;
}

std::optional<TargetRow> Project::target(std::int64_t observation_id) const
{
  Transaction tx(impl_->db, Transaction::Kind::deferred);
  std::vector<TargetRow> out = impl_->target_rows("WHERE t.observation_id = ?", observation_id, false);
  tx.commit();
  return out.empty() ? std::nullopt : std::optional(std::move(out.front()));
}

std::vector<TargetRow> Project::Impl::target_rows(
  std::string_view where, std::optional<std::int64_t> key, bool raw) const
{
  const Impl& p = *this;
  const std::string uncertainty = p.schema >= 2 ? "t.ce90, t.le90, t.sep" : "NULL, NULL, NULL";
  const bool with_reported = p.schema >= 4;
  std::string reported_columns;
  if (with_reported)
  {
    for (const std::string_view column : detail::kReportedSigmaColumns)
    {
      reported_columns += fmt::format(", o.{}", column);
    }
  }
  Statement s = db.prepare(fmt::format(
    "SELECT t.fid, t.observation_id, t.name, t.session, t.lat, t.lon, t.h, t.e, t.n, t.u, {}, t.calibrated, "
    "t.calibration_id, t.session_id, o.time, o.lat, o.lon, o.h, o.heading, o.pitch, o.roll, o.range{} "
    "FROM targets t JOIN observations o ON o.id = t.observation_id {} ORDER BY t.observation_id",
    uncertainty, reported_columns, where));
  if (key)
  {
    s.bind(1, *key);
  }
  // What holds for each session's shots (core shot.hpp), read once a session.
  struct SessionState
  {
    SessionModels models;
    LocalFrame frame;
  };
  std::map<std::int64_t, SessionState> states;
  std::vector<TargetRow> out;
  while (s.step())
  {
    TargetRow t;
    t.fid = s.column_int(0);
    t.observation_id = s.column_int(1);
    t.name = s.column_text(2);
    t.session = s.column_text(3);
    t.position = {s.column_double(4), s.column_double(5), s.column_double(6)};
    t.enu = Vector3(s.column_double(7), s.column_double(8), s.column_double(9));
    t.ce90 = s.column_optional_double(10);
    t.le90 = s.column_optional_double(11);
    t.sep = s.column_optional_double(12);
    t.calibrated = s.column_int(13) != 0;
    t.calibration_id = s.column_optional_int(14);
    t.session_id = s.column_int(15);
    t.observation = read_observation(s, 16);
    t.time = t.observation.time;
    if (with_reported)
    {
      t.reported = read_reported(s, 24);
    }
    auto state = states.find(t.session_id);
    if (state == states.end())
    {
      state = states
                .emplace(t.session_id,
                  SessionState{p.session_models(t.session_id, p.active(t.session_id)),
                    LocalFrame(p.session_origin(t.session_id))})
                .first;
    }
    if (raw)
    {
      t.calibrated = false;
      t.calibration_id.reset();
    }
    t.shot = derive_shot(t.observation, t.reported, state->second.models, t.calibrated);
    out.push_back(std::move(t));
  }
  if (raw)
  {
    // Through the batch path, as import and recompute position them, a session at a time.
    for (const auto& [sid, state] : states)
    {
      std::vector<std::size_t> rows;
      std::vector<Observation> obs;
      std::vector<ShotSigma> reported;
      for (std::size_t i = 0; i < out.size(); ++i)
      {
        if (out[i].session_id == sid)
        {
          rows.push_back(i);
          obs.push_back(out[i].shot.corrected);
          reported.push_back(out[i].reported);
        }
      }
      std::vector<TargetFix> fixes;
      std::vector<Figures> figures;
      position_all(obs, reported, state.models, false, fixes, figures);
      for (std::size_t k = 0; k < rows.size(); ++k)
      {
        TargetRow& t = out[rows[k]];
        t.position = fixes[k].geodetic;
        t.enu = state.frame.enu_from_ecef(fixes[k].ecef);
        if (t.ce90)
        {
          t.ce90 = figures[k].ce90;
          t.le90 = figures[k].le90;
          t.sep = figures[k].sep50;
        }
      }
    }
  }
  return out;
}

std::vector<Sighting> Project::observations(const std::string& session) const
{
  Connection& db = impl_->db;
  Transaction tx(db, Transaction::Kind::deferred);
  const std::int64_t id = impl_->session_id(session);
  Statement s = db.prepare(
    fmt::format("SELECT kind, name, line, {} FROM observations WHERE session_id = ? ORDER BY id", kObservationColumns));
  s.bind(1, id);
  std::vector<Sighting> out;
  while (s.step())
  {
    Sighting sg;
    sg.kind = s.column_text(0) == "reference" ? SightingKind::reference : SightingKind::target;
    sg.name = s.column_text(1);
    sg.line = static_cast<std::size_t>(s.column_optional_int(2).value_or(0));
    sg.observation = read_observation(s, 3);
    out.push_back(std::move(sg));
  }
  tx.commit();
  return out;
}

std::vector<StoredReference> Project::references(const std::optional<std::string>& session) const
{
  Connection& db = impl_->db;
  Transaction tx(db, Transaction::Kind::deferred);
  const std::optional<std::int64_t> id = session ? std::optional(impl_->session_id(*session)) : std::nullopt;
  Statement s = db.prepare(fmt::format("SELECT session, name, lat, lon, h, sigma_m FROM reference_points {} ORDER BY fid",
    id ? "WHERE session_id = ?" : ""));
  if (id)
  {
    s.bind(1, *id);
  }
  std::vector<StoredReference> out;
  while (s.step())
  {
    StoredReference r;
    r.session = s.column_text(0);
    r.point.name = s.column_text(1);
    r.point.position = {s.column_double(2), s.column_double(3), s.column_double(4)};
    r.point.sigma = s.column_double(5);
    out.push_back(std::move(r));
  }
  tx.commit();
  return out;
}

std::int64_t Project::store_calibration(const std::string& session, const std::string& method,
  const Calibration& calibration, double residual_rms_m, const std::string& report_json,
  const std::optional<SensorModel>& calibrated_model)
{
  Impl& p = *impl_;
  p.check_writable();
  if (!(std::isfinite(calibration.heading_bias) && std::isfinite(calibration.pitch_bias) &&
        std::isfinite(calibration.range_scale) && calibration.range_scale > 0 &&
        calibration.observer_offset_enu.allFinite()))
  {
    throw Error(fmt::format("{}: the calibration of session '{}' has a non-finite value or a range scale <= 0 "
                            "(expected finite biases and offsets and a range scale > 0)",
      p.where(), session));
  }
  Connection& db = p.db;
  Transaction tx(db);
  const std::int64_t id = p.session_id(session);
  db.prepare("UPDATE calibrations SET active = 0 WHERE session_id = ?").bind(1, id).run();
  db.prepare("INSERT INTO calibrations (session_id, method, heading_bias_deg, pitch_bias_deg, range_scale, offset_e_m, "
             "offset_n_m, offset_u_m, residual_rms_m, report_json, active) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 1)")
    .bind(1, id)
    .bind(2, method)
    .bind(3, calibration.heading_bias)
    .bind(4, calibration.pitch_bias)
    .bind(5, calibration.range_scale)
    .bind(6, calibration.observer_offset_enu.x())
    .bind(7, calibration.observer_offset_enu.y())
    .bind(8, calibration.observer_offset_enu.z())
    .bind(9, residual_rms_m)
    .bind(10, report_json)
    .run();
  const std::int64_t cal_id = db.last_insert_rowid();
  if (calibrated_model && p.schema >= 3)
  {
    std::string set;
    for (const std::string_view column : detail::kSensorColumns)
    {
      set += fmt::format("{}{} = ?", set.empty() ? "" : ", ", column);
    }
    Statement update = db.prepare(fmt::format("UPDATE calibrations SET {} WHERE id = ?", set));
    const auto values = detail::sensor_values(*calibrated_model);
    for (std::size_t i = 0; i < values.size(); ++i)
    {
      update.bind(static_cast<int>(i) + 1, values[i]);
    }
    update.bind(static_cast<int>(values.size()) + 1, cal_id);
    update.run();
  }
  detail::touch_contents(db, "calibrations");
  p.recompute(id);
  tx.commit();
  return cal_id;
}

void Project::remove_calibration(const std::string& session)
{
  Impl& p = *impl_;
  p.check_writable();
  Transaction tx(p.db);
  const std::int64_t id = p.session_id(session);
  p.db.prepare("UPDATE calibrations SET active = 0 WHERE session_id = ?").bind(1, id).run();
  detail::touch_contents(p.db, "calibrations");
  p.recompute(id);
  tx.commit();
}

std::vector<StoredCalibration> Project::calibrations(const std::string& session) const
{
  Connection& db = impl_->db;
  Transaction tx(db, Transaction::Kind::deferred);
  const std::int64_t id = impl_->session_id(session);
  Statement s = db.prepare("SELECT id, method, created, heading_bias_deg, pitch_bias_deg, range_scale, offset_e_m, "
                           "offset_n_m, offset_u_m, residual_rms_m, report_json, active FROM calibrations "
                           "WHERE session_id = ? ORDER BY id");
  s.bind(1, id);
  std::vector<StoredCalibration> out;
  while (s.step())
  {
    StoredCalibration c;
    c.id = s.column_int(0);
    c.session = session;
    c.method = s.column_text(1);
    c.created = s.column_text(2);
    c.calibration = read_calibration(s, 3);
    c.residual_rms_m = s.column_optional_double(9).value_or(0);
    c.report_json = s.column_text(10);
    c.active = s.column_int(11) != 0;
    out.push_back(std::move(c));
  }
  tx.commit();
  return out;
}

std::optional<StoredCalibration> Project::active_calibration(const std::string& session) const
{
  std::optional<StoredCalibration> found;
  for (StoredCalibration& c : calibrations(session))
  {
    if (c.active)
    {
      found = std::move(c);
    }
  }
  return found;
}

std::int64_t Project::recompute_targets(const std::string& session)
{
  Impl& p = *impl_;
  p.check_writable();
  Transaction tx(p.db);
  const std::int64_t n = p.recompute(p.session_id(session));
  tx.commit();
  return n;
}

IntegrityReport Project::check_integrity() const
{
  IntegrityReport report;
  Connection& db = impl_->db;
  Statement integrity = db.prepare("PRAGMA integrity_check");
  while (integrity.step())
  {
    const std::string line = integrity.column_text(0);
    if (line != "ok")
    {
      report.problems.push_back(line);
    }
  }
  Statement fk = db.prepare("PRAGMA foreign_key_check");
  while (fk.step())
  {
    report.problems.push_back(fmt::format("foreign key: table {} row {} refers to a missing row of {}",
      fk.column_text(0), fk.column_int(1), fk.column_text(2)));
  }
  report.ok = report.problems.empty();
  return report;
}

std::optional<std::int64_t> Project::last_observation_id(const std::string& session) const
{
  Connection& db = impl_->db;
  Transaction tx(db, Transaction::Kind::deferred);
  const std::int64_t id = impl_->session_id(session);
  Statement s = db.prepare("SELECT max(id) FROM observations WHERE session_id = ?");
  s.bind(1, id);
  std::optional<std::int64_t> out;
  if (s.step())
  {
    out = s.column_optional_int(0);
  }
  tx.commit();
  return out;
}

bool Project::remove_observation(std::int64_t observation_id)
{
  Impl& p = *impl_;
  p.check_writable();
  Connection& db = p.db;
  Transaction tx(db);
  Statement find = db.prepare("SELECT session_id FROM observations WHERE id = ?");
  find.bind(1, observation_id);
  if (!find.step())
  {
    return false;
  }
  db.prepare("DELETE FROM targets WHERE observation_id = ?").bind(1, observation_id).run();
  db.prepare("DELETE FROM observer_positions WHERE observation_id = ?").bind(1, observation_id).run();
  db.prepare("DELETE FROM observations WHERE id = ?").bind(1, observation_id).run();
  for (const std::string_view table : detail::kFeatureTables)
  {
    detail::touch_contents(db, table);
  }
  detail::touch_contents(db, "observations");
  tx.commit();
  return true;
}

std::int64_t Project::rename_target(const std::string& session, const std::string& from, const std::string& to)
{
  Impl& p = *impl_;
  p.check_writable();
  if (to.empty())
  {
    throw UsageError("the new target name is empty (expected a name)");
  }
  Connection& db = p.db;
  Transaction tx(db);
  const std::int64_t id = p.session_id(session);
  Statement ref = db.prepare("SELECT 1 FROM reference_points WHERE session_id = ? AND name = ?");
  ref.bind(1, id).bind(2, to);
  if (ref.step())
  {
    throw UsageError(fmt::format("'{}' is the name of a reference point of session '{}' (expected a target name "
                                 "that no reference point uses)",
      to, session));
  }
  if (from != to)
  {
    Statement taken = db.prepare("SELECT 1 FROM targets WHERE session_id = ? AND name = ?");
    taken.bind(1, id).bind(2, to);
    if (taken.step())
    {
      throw UsageError(fmt::format("session '{}' already has a target named '{}' (expected a new name)", session, to));
    }
  }
  Statement count = db.prepare("SELECT count(*) FROM targets WHERE session_id = ? AND name = ?");
  count.bind(1, id).bind(2, from);
  count.step();
  const std::int64_t n = count.column_int(0);
  if (n == 0 || from == to)
  {
    return n;
  }
  db.prepare("UPDATE observer_positions SET sighted = ? WHERE session_id = ? AND observation_id IN "
             "(SELECT observation_id FROM targets WHERE session_id = ? AND name = ?)")
    .bind(1, to)
    .bind(2, id)
    .bind(3, id)
    .bind(4, from)
    .run();
  db.prepare("UPDATE targets SET name = ? WHERE session_id = ? AND name = ?").bind(1, to).bind(2, id).bind(3, from).run();
  detail::touch_contents(db, "targets");
  detail::touch_contents(db, "observer_positions");
  tx.commit();
  return n;
}

} // namespace tnav::storage
