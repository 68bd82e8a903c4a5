// The schema's history, in one place. A migration is never edited after release: a change is a
// new entry at the end. Each runs in its own transaction together with its schema_version row.
#include "db/store_impl.hpp"

#include <string>

namespace sowsim::db {
namespace {

struct Migration {
    int version;
    const char* summary;
    const char* sql;
};

constexpr Migration kMigrations[] = {
    {1, "jobs, results, metrics, traces, events", R"SQL(
CREATE TABLE jobs (
  seq              INTEGER PRIMARY KEY AUTOINCREMENT,
  id               TEXT NOT NULL UNIQUE,
  state            TEXT NOT NULL CHECK (state IN
                     ('queued','leased','running','succeeded','failed','cancelled')),
  device           TEXT NOT NULL,
  fidelity         TEXT NOT NULL,
  name             TEXT,
  tags             TEXT NOT NULL DEFAULT '[]',
  priority         INTEGER NOT NULL DEFAULT 0,
  attempts         INTEGER NOT NULL DEFAULT 0,
  max_attempts     INTEGER NOT NULL DEFAULT 3,
  worker_id        TEXT,
  lease_expires_at INTEGER,
  not_before       INTEGER NOT NULL DEFAULT 0,
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  progress         REAL NOT NULL DEFAULT 0,
  stage            TEXT,
  error            TEXT,
  created_at       INTEGER NOT NULL,
  updated_at       INTEGER NOT NULL,
  started_at       INTEGER,
  finished_at      INTEGER,
  idempotency_key  TEXT UNIQUE,
  body_hash        TEXT,
  sweep_id         TEXT,
  sweep_run        INTEGER,
  document         TEXT NOT NULL
);
CREATE INDEX jobs_queue ON jobs (fidelity, priority DESC, seq) WHERE state = 'queued';
CREATE INDEX jobs_active_lease ON jobs (lease_expires_at) WHERE state IN ('leased','running');
CREATE INDEX jobs_state_seq ON jobs (state, seq);
CREATE INDEX jobs_device_seq ON jobs (device, seq);
CREATE INDEX jobs_fidelity_seq ON jobs (fidelity, seq);
CREATE INDEX jobs_sweep_seq ON jobs (sweep_id, seq) WHERE sweep_id IS NOT NULL;
CREATE INDEX jobs_finished ON jobs (finished_at, seq) WHERE state = 'succeeded';

CREATE TABLE job_tags (
  tag     TEXT NOT NULL,
  job_seq INTEGER NOT NULL REFERENCES jobs (seq) ON DELETE CASCADE,
  PRIMARY KEY (tag, job_seq)
) WITHOUT ROWID;
CREATE INDEX job_tags_job ON job_tags (job_seq);

CREATE TABLE results (
  job_seq     INTEGER PRIMARY KEY REFERENCES jobs (seq) ON DELETE CASCADE,
  result      TEXT NOT NULL,
  recorded_at INTEGER NOT NULL
);

CREATE TABLE result_metrics (
  job_seq INTEGER NOT NULL REFERENCES jobs (seq) ON DELETE CASCADE,
  name    TEXT NOT NULL,
  value   REAL NOT NULL,
  PRIMARY KEY (job_seq, name)
) WITHOUT ROWID;
CREATE INDEX result_metrics_by_value ON result_metrics (name, value, job_seq);

CREATE TABLE traces (
  job_seq INTEGER PRIMARY KEY REFERENCES jobs (seq) ON DELETE CASCADE,
  path    TEXT NOT NULL,
  size    INTEGER NOT NULL,
  sha256  TEXT
);

CREATE TABLE job_events (
  id      INTEGER PRIMARY KEY,
  job_seq INTEGER NOT NULL REFERENCES jobs (seq) ON DELETE CASCADE,
  at      INTEGER NOT NULL,
  kind    TEXT NOT NULL,
  detail  TEXT NOT NULL DEFAULT '{}'
);
CREATE INDEX job_events_job ON job_events (job_seq, id);
)SQL"},
    {2, "sweeps, schedules and their history", R"SQL(
CREATE TABLE sweeps (
  seq             INTEGER PRIMARY KEY AUTOINCREMENT,
  id              TEXT NOT NULL UNIQUE,
  name            TEXT,
  state           TEXT NOT NULL CHECK (state IN ('running','completed','cancelled')),
  base            TEXT NOT NULL,
  spec            TEXT NOT NULL,
  design          TEXT NOT NULL,
  n_runs          INTEGER NOT NULL,
  analysis        TEXT,
  analysis_error  TEXT,
  verification_job_id TEXT,
  schedule_id     TEXT,
  idempotency_key TEXT UNIQUE,
  body_hash       TEXT,
  created_at      INTEGER NOT NULL,
  updated_at      INTEGER NOT NULL,
  finished_at     INTEGER
);
CREATE INDEX sweeps_state_seq ON sweeps (state, seq);
CREATE INDEX sweeps_schedule_seq ON sweeps (schedule_id, seq) WHERE schedule_id IS NOT NULL;

CREATE TABLE schedules (
  seq          INTEGER PRIMARY KEY AUTOINCREMENT,
  id           TEXT NOT NULL UNIQUE,
  name         TEXT,
  cron         TEXT NOT NULL,
  timezone     TEXT NOT NULL,
  template     TEXT NOT NULL,
  overlap      TEXT NOT NULL CHECK (overlap IN ('skip')),
  enabled      INTEGER NOT NULL DEFAULT 1,
  next_fire_at INTEGER,
  last_fire_at INTEGER,
  created_at   INTEGER NOT NULL,
  updated_at   INTEGER NOT NULL
);
CREATE INDEX schedules_due ON schedules (next_fire_at) WHERE enabled = 1;

CREATE TABLE schedule_runs (
  id            INTEGER PRIMARY KEY,
  schedule_seq  INTEGER NOT NULL REFERENCES schedules (seq) ON DELETE CASCADE,
  scheduled_for INTEGER NOT NULL,
  fired_at      INTEGER NOT NULL,
  outcome       TEXT NOT NULL CHECK (outcome IN ('created','skipped_overlap','error')),
  sweep_id      TEXT,
  detail        TEXT NOT NULL DEFAULT '{}'
);
CREATE INDEX schedule_runs_by_schedule ON schedule_runs (schedule_seq, id);
)SQL"},
    {3, "queue index ordered like the lease query", R"SQL(
DROP INDEX jobs_queue;
CREATE INDEX jobs_queue_order ON jobs (priority DESC, seq) WHERE state = 'queued';
)SQL"},
    {4, "lease tokens fence heartbeats and completions", R"SQL(
ALTER TABLE jobs ADD COLUMN lease_token TEXT;
ALTER TABLE jobs ADD COLUMN completed_token TEXT;
)SQL"},
    {5, "trade studies and their rungs", R"SQL(
CREATE TABLE trade_studies (
  seq             INTEGER PRIMARY KEY AUTOINCREMENT,
  id              TEXT NOT NULL UNIQUE,
  name            TEXT,
  state           TEXT NOT NULL CHECK (state IN ('running','completed','cancelled')),
  spec            TEXT NOT NULL,
  n_rungs         INTEGER NOT NULL,
  analysis        TEXT,
  analysis_error  TEXT,
  idempotency_key TEXT UNIQUE,
  body_hash       TEXT,
  created_at      INTEGER NOT NULL,
  updated_at      INTEGER NOT NULL,
  finished_at     INTEGER
);
CREATE INDEX trade_studies_state_seq ON trade_studies (state, seq);

CREATE TABLE trade_study_rungs (
  study_seq INTEGER NOT NULL REFERENCES trade_studies (seq) ON DELETE CASCADE,
  rung      INTEGER NOT NULL,
  job_seq   INTEGER NOT NULL REFERENCES jobs (seq),
  spec      TEXT NOT NULL,
  PRIMARY KEY (study_seq, rung)
) WITHOUT ROWID;
CREATE INDEX trade_study_rungs_job ON trade_study_rungs (job_seq);
)SQL"},
    {6, "scoped API tokens, stored as SHA-256 digests", R"SQL(
CREATE TABLE api_tokens (
  id         TEXT PRIMARY KEY,
  name       TEXT NOT NULL,
  scopes     TEXT NOT NULL,
  sha256     TEXT NOT NULL UNIQUE,
  created_at INTEGER NOT NULL,
  revoked_at INTEGER
);
)SQL"},
    {7, "checkpoints of long DEM jobs (latest per job), dropped when the job ends", R"SQL(
CREATE TABLE job_checkpoints (
  job_seq             INTEGER PRIMARY KEY REFERENCES jobs (seq) ON DELETE CASCADE,
  attempt             INTEGER NOT NULL,
  worker_id           TEXT NOT NULL,
  simulated_s         REAL NOT NULL,
  replicate           INTEGER NOT NULL,
  replicates_finished INTEGER NOT NULL,
  size_bytes          INTEGER NOT NULL,
  sha256              TEXT NOT NULL,
  saved_at            INTEGER NOT NULL,
  data                TEXT NOT NULL
);
CREATE TRIGGER job_checkpoints_drop_when_done AFTER UPDATE OF state ON jobs
  WHEN NEW.state IN ('succeeded', 'failed', 'cancelled')
BEGIN
  DELETE FROM job_checkpoints WHERE job_seq = NEW.seq;
END;
)SQL"},
    {8, "calibrations of the analytic fill model and their DEM runs", R"SQL(
CREATE TABLE calibrations (
  seq             INTEGER PRIMARY KEY AUTOINCREMENT,
  id              TEXT NOT NULL UNIQUE,
  name            TEXT,
  device          TEXT NOT NULL,
  version         INTEGER NOT NULL,
  state           TEXT NOT NULL CHECK (state IN ('running','completed','failed','cancelled')),
  spec            TEXT NOT NULL,
  n_runs          INTEGER NOT NULL,
  fit             TEXT,
  fit_error       TEXT,
  idempotency_key TEXT UNIQUE,
  body_hash       TEXT,
  created_at      INTEGER NOT NULL,
  updated_at      INTEGER NOT NULL,
  finished_at     INTEGER,
  UNIQUE (device, version)
);
CREATE INDEX calibrations_state_seq ON calibrations (state, seq);

CREATE TABLE calibration_runs (
  calibration_seq INTEGER NOT NULL REFERENCES calibrations (seq) ON DELETE CASCADE,
  run             INTEGER NOT NULL,
  job_seq         INTEGER NOT NULL REFERENCES jobs (seq),
  spec            TEXT NOT NULL,
  PRIMARY KEY (calibration_seq, run)
) WITHOUT ROWID;
CREATE INDEX calibration_runs_job ON calibration_runs (job_seq);
)SQL"},
};

} // namespace

Result<int> migrate(sql::Connection& conn, Millis now) {
    if (auto r = conn.exec("CREATE TABLE IF NOT EXISTS schema_version ("
                           " version INTEGER PRIMARY KEY, summary TEXT NOT NULL,"
                           " applied_at INTEGER NOT NULL)");
        !r)
        return r.take_error();
    int current = 0;
    {
        auto st = conn.prepare("SELECT COALESCE(MAX(version), 0) FROM schema_version");
        if (!st)
            return st.take_error();
        if (st->step())
            current = static_cast<int>(st->int64(0));
    }
    const int newest = kMigrations[std::size(kMigrations) - 1].version;
    if (current > newest) {
        return Error{ErrorCode::unsupported,
                     "database schema version " + std::to_string(current) +
                         " is newer than this server (" + std::to_string(newest) + ")",
                     {}};
    }
    for (const Migration& m : kMigrations) {
        if (m.version <= current)
            continue;
        if (auto r = conn.exec("BEGIN IMMEDIATE"); !r)
            return r.take_error();
        auto applied = [&]() -> Result<void> {
            if (auto r = conn.exec(m.sql); !r)
                return r;
            auto st = conn.prepare(
                "INSERT INTO schema_version (version, summary, applied_at) VALUES (?, ?, ?)");
            if (!st)
                return st.take_error();
            st->bind(1, m.version).bind(2, m.summary).bind(3, now);
            return st->run();
        }();
        if (!applied) {
            (void)conn.exec("ROLLBACK");
            Error e = applied.take_error();
            e.message = "migration " + std::to_string(m.version) + " failed: " + e.message;
            return e;
        }
        if (auto r = conn.exec("COMMIT"); !r)
            return r.take_error();
        current = m.version;
    }
    return current;
}

} // namespace sowsim::db
