-- 0005: how many times a run was left `running` by a process that died (kill -9,
-- a crash, a power cut), counted at the next start. A run that keeps taking
-- the server down is failed once it reaches the server's --max-attempts
-- instead of being tried at every start for ever.
ALTER TABLE runs ADD COLUMN crashes INTEGER NOT NULL DEFAULT 0;
