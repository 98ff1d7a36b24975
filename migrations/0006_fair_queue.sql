-- 0006: a fair queue. Workers claim from the experiment with the highest
-- priority (an optional integer of the experiment, default 0) and, among
-- equals, from the one whose last run was claimed longest ago (last_claim: a
-- sequence number, 0 = never): round-robin across experiments instead of
-- first-come by experiment, so a 1-run experiment does not wait behind a
-- 200-run one.
ALTER TABLE experiments ADD COLUMN priority INTEGER NOT NULL DEFAULT 0;
ALTER TABLE experiments ADD COLUMN last_claim INTEGER NOT NULL DEFAULT 0;
CREATE INDEX experiments_by_last_claim ON experiments (last_claim);
