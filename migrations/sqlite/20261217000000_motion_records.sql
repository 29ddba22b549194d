-- Uploaded motion records (POST /api/v1/motion-records): the CSV as sent, validated by
-- the core's parser before it is stored, and the summary the parser made of it. A
-- record is immutable once stored: a scenario names it by id, and a re-run of that
-- scenario must feel exactly the motion the first run felt. The id is derived from the
-- name and the CSV (sha256), the worker checks it, and an UPDATE is refused here.

CREATE TABLE motion_records (
    id          TEXT PRIMARY KEY,          -- 16 hex digits of sha256(name, NUL, csv)
    name        TEXT NOT NULL,
    sha256      TEXT NOT NULL,             -- of the CSV text alone (sha256sum of the file)
    bytes       INTEGER NOT NULL,          -- length of the CSV text
    summary     TEXT NOT NULL,             -- JSON: rows, rate_hz, duration_s, … (RecordInfo)
    csv         TEXT NOT NULL,
    created_ms  INTEGER NOT NULL
);

CREATE INDEX motion_records_created ON motion_records (created_ms, id);

CREATE TRIGGER motion_records_immutable BEFORE UPDATE ON motion_records
BEGIN
    SELECT RAISE(ABORT, 'motion records are immutable');
END;
