-- Uploaded motion records (POST /api/v1/motion-records): the CSV as sent, validated by
-- the core's parser before it is stored, and the summary the parser made of it. A
-- record is immutable once stored: a scenario names it by id, and a re-run of that
-- scenario must feel exactly the motion the first run felt. The id is derived from the
-- name and the CSV (sha256), the worker checks it, and an UPDATE is refused here.

CREATE TABLE motion_records (
    id          TEXT PRIMARY KEY,
    name        TEXT NOT NULL,
    sha256      TEXT NOT NULL,
    bytes       BIGINT NOT NULL,
    summary     TEXT NOT NULL,
    csv         TEXT NOT NULL,
    created_ms  BIGINT NOT NULL
);

CREATE INDEX motion_records_created ON motion_records (created_ms, id);

CREATE FUNCTION motion_records_immutable() RETURNS trigger AS $$
BEGIN
    RAISE EXCEPTION 'motion records are immutable';
END
$$ LANGUAGE plpgsql;

CREATE TRIGGER motion_records_immutable BEFORE UPDATE ON motion_records
    FOR EACH ROW EXECUTE FUNCTION motion_records_immutable();
