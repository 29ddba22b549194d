-- The history (`GET /api/v1/scenarios`): newest first, by a cursor on (created_ms, id);
-- and a sweep's jobs by their sweep (the history aggregates them).
CREATE INDEX scenarios_history ON scenarios (created_ms DESC, id DESC) WHERE sweep_id IS NULL;
CREATE INDEX sweeps_history ON sweeps (created_ms DESC, id DESC);
CREATE INDEX scenarios_sweep ON scenarios (sweep_id);
