-- 0002: the world a run started from (arena, obstacles, rubbish positions), as
-- the simulator describes it, so that a finished run can be replayed.
CREATE TABLE run_worlds (
  run_id INTEGER PRIMARY KEY REFERENCES runs (id) ON DELETE CASCADE,
  world_json TEXT NOT NULL
);
CREATE INDEX traces_by_robot ON traces (run_id, robot, t_s);
