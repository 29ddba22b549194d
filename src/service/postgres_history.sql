SELECT * FROM (
  SELECT CASE s.b->>'job' WHEN 'assessment' THEN 'assessment' ELSE 'scenario' END::TEXT
      AS kind, s.id, s.name, j.status, j.progress, s.created_ms,
    j.finished_ms,
    shipevac_str(s.b->'ship') AS ship,
    CASE WHEN jsonb_typeof(s.b->'ship') = 'object'
      THEN shipevac_str(s.b->'ship'->'name') END AS ship_name,
    shipevac_num(s.b->'sea'->'points') AS sea_points,
    shipevac_num(s.b->'sea'->'hs_m') AS hs_m,
    shipevac_num(s.b->'sea'->'tp_s') AS tp_s,
    CASE jsonb_typeof(s.b->'sea'->'record') WHEN 'string' THEN s.b->'sea'->>'record'
      WHEN 'object' THEN COALESCE(shipevac_str(s.b->'sea'->'record'->'name'),
        shipevac_str(s.b->'sea'->'record'->'id'), 'inline') END AS record,
    shipevac_num(s.b->'speed_kn') AS speed_kn,
    shipevac_num(s.b->'heading_deg') AS heading_deg,
    NULL::TEXT AS sea_list, NULL::TEXT AS speed_list, NULL::TEXT AS heading_list,
    shipevac_num(shipevac_jsonb(r.report) #> '{summary,evacuation_time_s,p95}') AS p95,
    1::BIGINT AS jobs,
    (CASE WHEN j.status IN ('done', 'failed', 'cancelled') THEN 1 ELSE 0 END)::BIGINT
      AS jobs_final
  FROM (SELECT id, name, created_ms, COALESCE(shipevac_jsonb(body), '{}'::JSONB) AS b
        FROM scenarios
        WHERE sweep_id IS NULL
          AND ($1::BIGINT IS NULL OR created_ms < $1 OR (created_ms = $1 AND id < $2::TEXT))) s
  JOIN jobs j ON j.id = s.id
  LEFT JOIN results r ON r.job_id = s.id
  WHERE ($3::TEXT IS NULL OR shipevac_str(s.b->'ship') = $3)
    AND ($4::TEXT IS NULL OR j.status = $4)
    AND j.parent_id IS NULL
  ORDER BY s.created_ms DESC, s.id DESC LIMIT $5) a
UNION ALL
SELECT * FROM (
  SELECT * FROM (
    SELECT 'sweep'::TEXT AS kind, w.id, COALESCE(shipevac_str(w.b->'name'), '') AS name,
      CASE WHEN COUNT(*) FILTER (WHERE j.status = 'queued') = COUNT(*) THEN 'queued'
        WHEN COUNT(*) FILTER (WHERE j.status IN ('queued', 'running')) > 0 THEN 'running'
        WHEN COUNT(*) FILTER (WHERE j.status = 'done') = COUNT(*) THEN 'done'
        WHEN COUNT(*) FILTER (WHERE j.status = 'failed') > 0 THEN 'failed'
        ELSE 'cancelled' END AS status,
      AVG(j.progress) AS progress, w.created_ms,
      CASE WHEN COUNT(*) FILTER (WHERE j.status IN ('queued', 'running')) = 0
        THEN MAX(j.finished_ms) END AS finished_ms,
      shipevac_str(w.b->'scenario'->'ship') AS ship,
      CASE WHEN jsonb_typeof(w.b->'scenario'->'ship') = 'object'
        THEN shipevac_str(w.b->'scenario'->'ship'->'name') END AS ship_name,
      NULL::DOUBLE PRECISION AS sea_points, NULL::DOUBLE PRECISION AS hs_m,
      NULL::DOUBLE PRECISION AS tp_s, NULL::TEXT AS record,
      shipevac_num(w.b->'scenario'->'speed_kn') AS speed_kn,
      shipevac_num(w.b->'scenario'->'heading_deg') AS heading_deg,
      (w.b->'sea_points')::TEXT AS sea_list, (w.b->'speeds_kn')::TEXT AS speed_list,
      (w.b->'headings_deg')::TEXT AS heading_list,
      MIN(shipevac_num(shipevac_jsonb(r.report)->'advice'->'best_p95_s')) AS p95,
      COUNT(*) AS jobs,
      COUNT(*) FILTER (WHERE j.status IN ('done', 'failed', 'cancelled')) AS jobs_final
    FROM (SELECT id, created_ms, COALESCE(shipevac_jsonb(body), '{}'::JSONB) AS b
          FROM sweeps
          WHERE $1::BIGINT IS NULL OR created_ms < $1 OR (created_ms = $1 AND id < $2::TEXT)) w
    JOIN scenarios s ON s.sweep_id = w.id
    JOIN jobs j ON j.id = s.id
    LEFT JOIN results r ON r.job_id = j.id
    WHERE $3::TEXT IS NULL OR shipevac_str(w.b->'scenario'->'ship') = $3
    GROUP BY w.id, w.created_ms, w.b) g
  WHERE $4::TEXT IS NULL OR g.status = $4
  ORDER BY g.created_ms DESC, g.id DESC LIMIT $5) b
ORDER BY created_ms DESC, id DESC LIMIT $5