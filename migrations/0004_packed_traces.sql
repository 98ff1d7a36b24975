-- 0004: traces stored as one row per (run, sample time) instead of one per
-- robot and sample: `robots` packs every robot's state at t_s (position,
-- speed, battery, flags, behaviour, gland activations and concentrations) as
-- server/store/trace_samples.hpp describes. Writing a sample is one INSERT
-- whatever the swarm's size (tracing cost ~4 us per robot and sample before).
-- Existing traces are packed by endoswarm_pack_trace, an aggregate the
-- migrator registers, so this file runs only inside endoswarm.
CREATE TABLE trace_samples (
  run_id INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  t_s REAL NOT NULL,
  robots BLOB NOT NULL,
  PRIMARY KEY (run_id, t_s)
) WITHOUT ROWID;

INSERT INTO trace_samples (run_id, t_s, robots)
  SELECT run_id, t_s,
         endoswarm_pack_trace(robot, x_m, y_m, theta_rad, speed_mps, battery, carrying, beacon,
                              crashed, behaviour, activation, concentration)
  FROM traces GROUP BY run_id, t_s ORDER BY run_id, t_s;

DROP TABLE traces;
