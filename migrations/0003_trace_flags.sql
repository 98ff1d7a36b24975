-- 0003: whether each robot's beacon was lit and whether a crash had stopped it
-- (disabled or stalled) at each trace sample, so that replays show beacon glow
-- and crashed marks as the live view does. Traces recorded before this version
-- read as beacon off and not crashed.
ALTER TABLE traces ADD COLUMN beacon INTEGER NOT NULL DEFAULT 0;
ALTER TABLE traces ADD COLUMN crashed INTEGER NOT NULL DEFAULT 0;
