-- The history (`GET /api/v1/scenarios`): newest first, by a cursor on (created_ms, id).
CREATE INDEX scenarios_history ON scenarios (created_ms DESC, id DESC) WHERE sweep_id IS NULL;
CREATE INDEX sweeps_history ON sweeps (created_ms DESC, id DESC);

-- Read stored documents for the list without letting one odd row fail the page: a text
-- that is not JSON is NULL, a value of another type is NULL.
CREATE FUNCTION shipevac_jsonb(t TEXT) RETURNS JSONB LANGUAGE plpgsql IMMUTABLE AS $$
BEGIN
    RETURN t::JSONB;
EXCEPTION WHEN others THEN
    RETURN NULL;
END
$$;
CREATE FUNCTION shipevac_num(j JSONB) RETURNS DOUBLE PRECISION LANGUAGE sql IMMUTABLE AS
$$ SELECT CASE WHEN jsonb_typeof(j) = 'number' THEN (j #>> '{}')::DOUBLE PRECISION END $$;
CREATE FUNCTION shipevac_str(j JSONB) RETURNS TEXT LANGUAGE sql IMMUTABLE AS
$$ SELECT CASE WHEN jsonb_typeof(j) = 'string' THEN j #>> '{}' END $$;
