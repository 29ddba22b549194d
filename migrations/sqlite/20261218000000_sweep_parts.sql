-- Sweeps split across workers: a sweep question's job (one per sea state) plans rounds
-- of *parts* (one option, a range of replications), each a job of its own whose
-- `parent_id` is the question's job. While its parts run the question's job stays
-- `running` with no lease (`lease_until_ms IS NULL`: no worker holds it and no claim
-- takes it); the transaction that ends its last part puts it back in the queue, and
-- the worker that claims it then joins the parts (next round, or the result).
ALTER TABLE jobs ADD COLUMN parent_id TEXT REFERENCES jobs(id);
CREATE INDEX jobs_parent ON jobs (parent_id) WHERE parent_id IS NOT NULL;
