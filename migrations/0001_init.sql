-- 0001: experiments, their runs (the durable queue), and what each run produced.
-- Times are Unix seconds (REAL). Statuses: queued, running, succeeded, failed, cancelled.
PRAGMA application_id = 1164862547;

CREATE TABLE experiments (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  name TEXT NOT NULL,
  config_json TEXT NOT NULL,
  status TEXT NOT NULL DEFAULT 'queued'
    CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  cancel_requested INTEGER NOT NULL DEFAULT 0,
  runs_total INTEGER NOT NULL,
  created_at REAL NOT NULL,
  started_at REAL,
  finished_at REAL
);
CREATE INDEX experiments_by_status ON experiments (status, id);

CREATE TABLE runs (
  id INTEGER PRIMARY KEY AUTOINCREMENT,
  experiment_id INTEGER NOT NULL REFERENCES experiments (id) ON DELETE CASCADE,
  robots INTEGER NOT NULL,
  repetition INTEGER NOT NULL,
  seed INTEGER NOT NULL,
  status TEXT NOT NULL DEFAULT 'queued'
    CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
  progress REAL NOT NULL DEFAULT 0,
  attempts INTEGER NOT NULL DEFAULT 0,
  queued_at REAL NOT NULL,
  started_at REAL,
  finished_at REAL,
  wall_s REAL,
  simulated_s REAL,
  error TEXT,
  metrics_json TEXT,
  result_json TEXT,
  gland_names_json TEXT,
  UNIQUE (experiment_id, robots, repetition)
);
CREATE INDEX runs_by_status ON runs (status, experiment_id, id);

CREATE TABLE checkpoints (
  run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  t_s REAL NOT NULL,
  collected INTEGER NOT NULL,
  per_robot_json TEXT NOT NULL,
  PRIMARY KEY (run_id, t_s)
) WITHOUT ROWID;

CREATE TABLE events (
  run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  seq INTEGER NOT NULL,
  t_s REAL NOT NULL,
  robot INTEGER NOT NULL,
  kind TEXT NOT NULL,
  success INTEGER NOT NULL,
  PRIMARY KEY (run_id, seq)
) WITHOUT ROWID;

-- One robot at one sample; activation and concentration are little-endian
-- float64 arrays in the run's gland order (runs.gland_names_json).
CREATE TABLE traces (
  run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  t_s REAL NOT NULL,
  robot INTEGER NOT NULL,
  x_m REAL NOT NULL,
  y_m REAL NOT NULL,
  theta_rad REAL NOT NULL,
  speed_mps REAL NOT NULL,
  battery REAL NOT NULL,
  carrying INTEGER NOT NULL,
  behaviour TEXT NOT NULL,
  activation BLOB NOT NULL,
  concentration BLOB NOT NULL,
  PRIMARY KEY (run_id, t_s, robot)
) WITHOUT ROWID;
