#include "offline/tune/study_store.h"

#include <sqlite3.h>

#include <stdexcept>
#include <utility>

namespace acas::offline::tune {

namespace {

using nlohmann::json;

constexpr const char* kSchema = R"sql(
CREATE TABLE study (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  config_json TEXT NOT NULL,
  config_hash TEXT NOT NULL,
  created_utc TEXT NOT NULL);
CREATE TABLE trials (
  id INTEGER PRIMARY KEY,
  origin TEXT NOT NULL,
  parameters_json TEXT NOT NULL,
  status TEXT NOT NULL,
  value REAL,
  best_seed INTEGER NOT NULL DEFAULT -1,
  alert_variance REAL NOT NULL DEFAULT 0,
  unstable INTEGER NOT NULL DEFAULT 0,
  proposal_json TEXT NOT NULL,
  created_utc TEXT NOT NULL,
  started_utc TEXT NOT NULL DEFAULT '',
  finished_utc TEXT NOT NULL DEFAULT '');
CREATE TABLE runs (
  trial INTEGER NOT NULL REFERENCES trials (id),
  seed_index INTEGER NOT NULL,
  seed INTEGER NOT NULL,
  status TEXT NOT NULL,
  attempts INTEGER NOT NULL DEFAULT 0,
  job TEXT NOT NULL DEFAULT '',
  metrics_json TEXT NOT NULL DEFAULT 'null',
  result_json TEXT NOT NULL DEFAULT 'null',
  error TEXT NOT NULL DEFAULT '',
  started_utc TEXT NOT NULL DEFAULT '',
  finished_utc TEXT NOT NULL DEFAULT '',
  PRIMARY KEY (trial, seed_index));
)sql";

[[noreturn]] void fail(sqlite3* db, const std::filesystem::path& path, const std::string& what) {
  throw std::runtime_error(path.string() + ": " + what + ": " +
                           (db != nullptr ? sqlite3_errmsg(db) : "out of memory"));
}

// One prepared statement; binds by position from 1, steps, reads columns from 0.
class Statement {
 public:
  Statement(sqlite3* db, const std::filesystem::path& path, const char* sql)
      : db_(db), path_(path) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) {
      fail(db, path, "cannot prepare a statement (is this a study file?)");
    }
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, std::int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  Statement& bind(int i, double v) {
    sqlite3_bind_double(stmt_, i, v);
    return *this;
  }
  Statement& bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& bind_null(int i) {
    sqlite3_bind_null(stmt_, i);
    return *this;
  }
  // True while there is a row.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) {
      return true;
    }
    if (rc != SQLITE_DONE) {
      fail(db_, path_, "query failed");
    }
    return false;
  }
  std::int64_t integer(int c) const { return sqlite3_column_int64(stmt_, c); }
  double real(int c) const { return sqlite3_column_double(stmt_, c); }
  bool is_null(int c) const { return sqlite3_column_type(stmt_, c) == SQLITE_NULL; }
  std::string text(int c) const {
    const auto* t = sqlite3_column_text(stmt_, c);
    return t != nullptr ? reinterpret_cast<const char*>(t) : "";
  }

 private:
  sqlite3* db_;
  const std::filesystem::path& path_;
  sqlite3_stmt* stmt_ = nullptr;
};

void exec(sqlite3* db, const std::filesystem::path& path, const char* sql) {
  char* message = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string text = message != nullptr ? message : "unknown error";
    sqlite3_free(message);
    throw std::runtime_error(path.string() + ": " + text);
  }
}

sqlite3* open_db(const std::filesystem::path& path, int flags) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, flags, nullptr) != SQLITE_OK) {
    const std::string why = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    throw std::runtime_error(path.string() + ": cannot open the study file: " + why);
  }
  // Another process (`acas tune sweep` beside a running driver) may hold the lock briefly.
  sqlite3_busy_timeout(db, 30'000);
  exec(db, path, "PRAGMA foreign_keys = ON");
  return db;
}

Eigen::VectorXd vector_from_json(const std::string& text) {
  const std::vector<double> values = json::parse(text).get<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

template <typename T, std::size_t N>
T from_name(const std::string& name, const std::array<const char*, N>& names, const char* what) {
  for (std::size_t i = 0; i < N; ++i) {
    if (name == names[i]) {
      return static_cast<T>(i);
    }
  }
  throw std::runtime_error(std::string("study file: unknown ") + what + " '" + name + "'");
}

constexpr std::array<const char*, 4> kOrigins = {"lhs", "ei", "sweep", "box"};
constexpr std::array<const char*, 4> kStatuses = {"pending", "running", "done", "failed"};

constexpr const char* kRunColumns =
    "SELECT trial, seed_index, seed, status, attempts, job, metrics_json, result_json, error, "
    "started_utc, finished_utc FROM runs";

RunRecord read_run(const Statement& s) {
  RunRecord r;
  r.trial = s.integer(0);
  r.seed_index = static_cast<int>(s.integer(1));
  r.seed = static_cast<std::uint64_t>(s.integer(2));
  r.status = run_status_from_string(s.text(3));
  r.attempts = static_cast<int>(s.integer(4));
  r.job = s.text(5);
  r.metrics = json::parse(s.text(6));
  r.result = json::parse(s.text(7));
  r.error = s.text(8);
  r.started_utc = s.text(9);
  r.finished_utc = s.text(10);
  return r;
}

}  // namespace

const char* to_string(TrialOrigin origin) {
  return kOrigins[static_cast<std::size_t>(origin)];
}
const char* to_string(RunStatus status) {
  return kStatuses[static_cast<std::size_t>(status)];
}
TrialOrigin trial_origin_from_string(const std::string& name) {
  return from_name<TrialOrigin>(name, kOrigins, "trial origin");
}
RunStatus run_status_from_string(const std::string& name) {
  return from_name<RunStatus>(name, kStatuses, "status");
}

json vector_json(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

// BEGIN IMMEDIATE takes the write lock at once, so two writers queue rather than deadlock; the
// destructor rolls back whatever was not committed (an exception on the way).
struct StudyStore::Transaction {
  explicit Transaction(const StudyStore& store) : store_(store) {
    exec(store.db_, store.path_, "BEGIN IMMEDIATE");
  }
  ~Transaction() {
    if (!committed_) {
      sqlite3_exec(store_.db_, "ROLLBACK", nullptr, nullptr, nullptr);
    }
  }
  void commit() {
    exec(store_.db_, store_.path_, "COMMIT");
    committed_ = true;
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

 private:
  const StudyStore& store_;
  bool committed_ = false;
};

StudyStore::StudyStore(std::filesystem::path path, sqlite3* db) : path_(std::move(path)), db_(db) {}
StudyStore::StudyStore(StudyStore&& other) noexcept
    : path_(std::move(other.path_)), db_(std::exchange(other.db_, nullptr)) {}
StudyStore& StudyStore::operator=(StudyStore&& other) noexcept {
  if (this != &other) {
    sqlite3_close(db_);
    path_ = std::move(other.path_);
    db_ = std::exchange(other.db_, nullptr);
  }
  return *this;
}
StudyStore::~StudyStore() {
  sqlite3_close(db_);
}

StudyStore StudyStore::create(const std::filesystem::path& path, const json& config,
                              const std::string& config_hash) {
  if (std::filesystem::exists(path)) {
    throw std::runtime_error(path.string() +
                             " exists: continue it with `acas tune resume --study " +
                             path.string() + "`, or name a new study file");
  }
  // Built under a temporary name and renamed, so a kill never leaves half a study file.
  const std::filesystem::path temporary = path.string() + ".creating";
  std::filesystem::remove(temporary);
  {
    StudyStore store(temporary, open_db(temporary, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE));
    Transaction t(store);
    exec(store.db_, temporary, kSchema);
    exec(store.db_, temporary,
         ("PRAGMA user_version = " + std::to_string(kStudySchemaVersion)).c_str());
    Statement(store.db_, temporary,
              "INSERT INTO study (id, config_json, config_hash, created_utc) VALUES (1, ?, ?, ?)")
        .bind(1, config.dump())
        .bind(2, config_hash)
        .bind(3, utc_now())
        .step();
    t.commit();
  }
  std::filesystem::rename(temporary, path);
  return open(path);
}

StudyStore StudyStore::open(const std::filesystem::path& path) {
  if (!std::filesystem::is_regular_file(path)) {
    throw std::runtime_error(path.string() +
                             ": no such study file; start one with `acas tune run --config "
                             "CONFIG --study " +
                             path.string() + "`");
  }
  StudyStore store(path, open_db(path, SQLITE_OPEN_READWRITE));
  int version = -1;
  {
    char* message = nullptr;
    auto read_version = [](void* out, int, char** values, char**) {
      *static_cast<int*>(out) = values[0] != nullptr ? std::atoi(values[0]) : -1;
      return 0;
    };
    if (sqlite3_exec(store.db_, "PRAGMA user_version", read_version, &version, &message) !=
        SQLITE_OK) {
      const std::string why = message != nullptr ? message : "unknown error";
      sqlite3_free(message);
      throw std::runtime_error(path.string() + ": not a study file (" + why + ")");
    }
  }
  if (version != kStudySchemaVersion) {
    throw std::runtime_error(
        path.string() + ": study file of schema version " + std::to_string(version) +
        ", this acas reads version " + std::to_string(kStudySchemaVersion) +
        (version == 0 ? " (not a study file)" : "; use the acas that wrote it") +
        "; the file was left unchanged");
  }
  return store;
}

json StudyStore::config() const {
  Statement s(db_, path_, "SELECT config_json FROM study WHERE id = 1");
  if (!s.step()) {
    throw std::runtime_error(path_.string() + ": the study file has no config");
  }
  return json::parse(s.text(0));
}

std::string StudyStore::config_hash() const {
  Statement s(db_, path_, "SELECT config_hash FROM study WHERE id = 1");
  return s.step() ? s.text(0) : "";
}

void StudyStore::set_config(const json& config, const std::string& config_hash) {
  Transaction t(*this);
  Statement(db_, path_, "UPDATE study SET config_json = ?, config_hash = ? WHERE id = 1")
      .bind(1, config.dump())
      .bind(2, config_hash)
      .step();
  t.commit();
}

std::int64_t StudyStore::add_trial(TrialOrigin origin, const Eigen::VectorXd& parameters,
                                   const std::vector<std::uint64_t>& seeds, const json& proposal) {
  Transaction t(*this);
  Statement(db_, path_,
            "INSERT INTO trials (origin, parameters_json, status, proposal_json, created_utc) "
            "VALUES (?, ?, 'pending', ?, ?)")
      .bind(1, std::string(to_string(origin)))
      .bind(2, vector_json(parameters).dump())
      .bind(3, proposal.dump())
      .bind(4, utc_now())
      .step();
  const std::int64_t id = sqlite3_last_insert_rowid(db_);
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    Statement(db_, path_,
              "INSERT INTO runs (trial, seed_index, seed, status) VALUES (?, ?, ?, 'pending')")
        .bind(1, id)
        .bind(2, static_cast<std::int64_t>(k))
        .bind(3, static_cast<std::int64_t>(seeds[k]))
        .step();
  }
  t.commit();
  return id;
}

std::vector<TrialRecord> StudyStore::trials() const {
  Statement s(db_, path_,
              "SELECT id, origin, parameters_json, status, value, best_seed, alert_variance, "
              "unstable, proposal_json, created_utc, started_utc, finished_utc FROM trials "
              "ORDER BY id");
  std::vector<TrialRecord> out;
  while (s.step()) {
    TrialRecord r;
    r.id = s.integer(0);
    r.origin = trial_origin_from_string(s.text(1));
    r.parameters = vector_from_json(s.text(2));
    r.status = run_status_from_string(s.text(3));
    if (!s.is_null(4)) {
      r.value = s.real(4);
    }
    r.best_seed = static_cast<int>(s.integer(5));
    r.alert_variance = s.real(6);
    r.unstable = s.integer(7) != 0;
    r.proposal = json::parse(s.text(8));
    r.created_utc = s.text(9);
    r.started_utc = s.text(10);
    r.finished_utc = s.text(11);
    out.push_back(std::move(r));
  }
  return out;
}

TrialRecord StudyStore::trial(std::int64_t id) const {
  for (TrialRecord& r : trials()) {
    if (r.id == id) {
      return std::move(r);
    }
  }
  throw std::invalid_argument(path_.string() + ": no trial " + std::to_string(id) +
                              " (`acas tune status --study " + path_.string() +
                              "` lists the trials)");
}

std::vector<RunRecord> StudyStore::runs(std::int64_t trial) const {
  Statement s(db_, path_,
              (std::string(kRunColumns) + " WHERE trial = ? ORDER BY seed_index").c_str());
  s.bind(1, trial);
  std::vector<RunRecord> out;
  while (s.step()) {
    out.push_back(read_run(s));
  }
  return out;
}

std::vector<RunRecord> StudyStore::all_runs() const {
  Statement s(db_, path_, (std::string(kRunColumns) + " ORDER BY trial, seed_index").c_str());
  std::vector<RunRecord> out;
  while (s.step()) {
    out.push_back(read_run(s));
  }
  return out;
}

void StudyStore::mark_trial_running(std::int64_t trial) {
  Transaction t(*this);
  Statement(db_, path_,
            "UPDATE trials SET status = 'running', started_utc = ? WHERE id = ? AND status = "
            "'pending'")
      .bind(1, utc_now())
      .bind(2, trial)
      .step();
  t.commit();
}

void StudyStore::mark_run_running(std::int64_t trial, int seed_index, const std::string& job) {
  Transaction t(*this);
  Statement(db_, path_,
            "UPDATE runs SET status = 'running', attempts = attempts + 1, job = ?, started_utc = "
            "? WHERE trial = ? AND seed_index = ?")
      .bind(1, job)
      .bind(2, utc_now())
      .bind(3, trial)
      .bind(4, static_cast<std::int64_t>(seed_index))
      .step();
  t.commit();
}

void StudyStore::record_run_failure(std::int64_t trial, int seed_index, const std::string& error,
                                    int max_attempts) {
  Transaction t(*this);
  Statement(db_, path_,
            "UPDATE runs SET status = CASE WHEN attempts >= ? THEN 'failed' ELSE 'pending' END, "
            "error = ?, job = '', finished_utc = ? WHERE trial = ? AND seed_index = ?")
      .bind(1, static_cast<std::int64_t>(max_attempts))
      .bind(2, error)
      .bind(3, utc_now())
      .bind(4, trial)
      .bind(5, static_cast<std::int64_t>(seed_index))
      .step();
  t.commit();
}

void StudyStore::record_run_done(std::int64_t trial, int seed_index, const json& metrics,
                                 const json& result) {
  Transaction t(*this);
  Statement(db_, path_,
            "UPDATE runs SET status = 'done', metrics_json = ?, result_json = ?, error = '', "
            "finished_utc = ? WHERE trial = ? AND seed_index = ? AND status != 'done'")
      .bind(1, metrics.dump())
      .bind(2, result.dump())
      .bind(3, utc_now())
      .bind(4, trial)
      .bind(5, static_cast<std::int64_t>(seed_index))
      .step();
  t.commit();
}

void StudyStore::reset_run(std::int64_t trial, int seed_index) {
  Transaction t(*this);
  Statement(db_, path_,
            "UPDATE runs SET status = 'pending', job = '' WHERE trial = ? AND seed_index = ? AND "
            "status = 'running'")
      .bind(1, trial)
      .bind(2, static_cast<std::int64_t>(seed_index))
      .step();
  t.commit();
}

void StudyStore::finish_trial(std::int64_t trial, RunStatus status, std::optional<double> value,
                              int best_seed, double alert_variance, bool unstable) {
  Transaction t(*this);
  Statement s(db_, path_,
              "UPDATE trials SET status = ?, value = ?, best_seed = ?, alert_variance = ?, "
              "unstable = ?, finished_utc = ? WHERE id = ?");
  s.bind(1, std::string(to_string(status)));
  if (value) {
    s.bind(2, *value);
  } else {
    s.bind_null(2);
  }
  s.bind(3, static_cast<std::int64_t>(best_seed))
      .bind(4, alert_variance)
      .bind(5, static_cast<std::int64_t>(unstable ? 1 : 0))
      .bind(6, utc_now())
      .bind(7, trial)
      .step();
  t.commit();
}

void StudyStore::rescore(const std::vector<Rescored>& values, const json& config,
                         const std::string& config_hash) {
  Transaction t(*this);
  for (const Rescored& r : values) {
    Statement(db_, path_, "UPDATE trials SET value = ?, best_seed = ? WHERE id = ?")
        .bind(1, r.value)
        .bind(2, static_cast<std::int64_t>(r.best_seed))
        .bind(3, r.trial)
        .step();
  }
  Statement(db_, path_, "UPDATE study SET config_json = ?, config_hash = ? WHERE id = 1")
      .bind(1, config.dump())
      .bind(2, config_hash)
      .step();
  t.commit();
}

}  // namespace acas::offline::tune
