-- 0004: traces stored as one row per (run, sample time) instead of one per
-- robot and sample: `robots` packs every robot's state at t_s (position,
-- speed, battery, flags, behaviour, gland activations and concentrations) as
-- server/store/trace_samples.hpp describes, so that writing a sample is one
-- INSERT whatever the swarm's size. A rowid table, appended to in rowid order:
-- its pages fill up, and a sample of up to ~25 robots stays on its page (an
-- index-organised WITHOUT ROWID table half-fills its pages when appended to and
-- moves rows over ~1000 bytes to overflow pages).
-- Existing traces are packed by endoswarm_pack_trace, an aggregate the
-- migrator registers, so this file runs only inside endoswarm.
CREATE TABLE trace_samples (
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  t_s REAL NOT NULL,
  robots BLOB NOT NULL
);
CREATE UNIQUE INDEX trace_samples_by_time ON trace_samples (run_id, t_s);

INSERT INTO trace_samples (run_id, t_s, robots)
  SELECT run_id, t_s,
         endoswarm_pack_trace(robot, x_m, y_m, theta_rad, speed_mps, battery, carrying, beacon,
                              crashed, behaviour, activation, concentration)
  FROM traces GROUP BY run_id, t_s ORDER BY run_id, t_s;

DROP TABLE traces;
