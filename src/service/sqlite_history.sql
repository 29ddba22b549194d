SELECT * FROM (
  SELECT CASE json_extract(s.b, '$.job') WHEN 'assessment' THEN 'assessment'
      ELSE 'scenario' END AS kind, s.id, s.name, j.status, j.progress, s.created_ms, j.finished_ms,
    CASE json_type(s.b, '$.ship') WHEN 'text' THEN json_extract(s.b, '$.ship') END,
    CASE json_type(s.b, '$.ship') WHEN 'object' THEN json_extract(s.b, '$.ship.name') END,
    CAST(json_extract(s.b, '$.sea.points') AS REAL),
    CAST(json_extract(s.b, '$.sea.hs_m') AS REAL),
    CAST(json_extract(s.b, '$.sea.tp_s') AS REAL),
    CASE json_type(s.b, '$.sea.record') WHEN 'text' THEN json_extract(s.b, '$.sea.record')
      WHEN 'object' THEN COALESCE(json_extract(s.b, '$.sea.record.name'),
        json_extract(s.b, '$.sea.record.id'), 'inline') END,
    CAST(json_extract(s.b, '$.speed_kn') AS REAL),
    CAST(json_extract(s.b, '$.heading_deg') AS REAL),
    NULL, NULL, NULL,
    CASE WHEN json_valid(r.report)
      THEN CAST(json_extract(r.report, '$.summary.evacuation_time_s.p95') AS REAL) END,
    1, CASE WHEN j.status IN ('done', 'failed', 'cancelled') THEN 1 ELSE 0 END
  FROM (SELECT id, name, created_ms, CASE WHEN json_valid(body) THEN body ELSE '{}' END AS b
        FROM scenarios
        WHERE sweep_id IS NULL
          AND (?1 IS NULL OR created_ms < ?1 OR (created_ms = ?1 AND id < ?2))) s
  JOIN jobs j ON j.id = s.id
  LEFT JOIN results r ON r.job_id = s.id
  WHERE (?3 IS NULL OR (json_type(s.b, '$.ship') = 'text' AND json_extract(s.b, '$.ship') = ?3))
    AND (?4 IS NULL OR j.status = ?4)
    AND j.parent_id IS NULL
  ORDER BY s.created_ms DESC, s.id DESC LIMIT ?5)
UNION ALL
SELECT * FROM (
  SELECT 'sweep', w.id, COALESCE(json_extract(w.b, '$.name'), ''),
    CASE WHEN SUM(j.status = 'queued') = COUNT(*) THEN 'queued'
      WHEN SUM(j.status IN ('queued', 'running')) > 0 THEN 'running'
      WHEN SUM(j.status = 'done') = COUNT(*) THEN 'done'
      WHEN SUM(j.status = 'failed') > 0 THEN 'failed'
      ELSE 'cancelled' END AS status,
    AVG(j.progress), w.created_ms,
    CASE WHEN SUM(j.status IN ('queued', 'running')) = 0 THEN MAX(j.finished_ms) END,
    CASE json_type(w.b, '$.scenario.ship') WHEN 'text'
      THEN json_extract(w.b, '$.scenario.ship') END,
    CASE json_type(w.b, '$.scenario.ship') WHEN 'object'
      THEN json_extract(w.b, '$.scenario.ship.name') END,
    NULL, NULL, NULL, NULL,
    CAST(json_extract(w.b, '$.scenario.speed_kn') AS REAL),
    CAST(json_extract(w.b, '$.scenario.heading_deg') AS REAL),
    json_extract(w.b, '$.sea_points'), json_extract(w.b, '$.speeds_kn'),
    json_extract(w.b, '$.headings_deg'),
    MIN(CASE WHEN json_valid(r.report)
      THEN CAST(json_extract(r.report, '$.advice.best_p95_s') AS REAL) END),
    COUNT(*), SUM(j.status IN ('done', 'failed', 'cancelled'))
  FROM (SELECT id, created_ms, CASE WHEN json_valid(body) THEN body ELSE '{}' END AS b
        FROM sweeps
        WHERE ?1 IS NULL OR created_ms < ?1 OR (created_ms = ?1 AND id < ?2)) w
  JOIN scenarios s ON s.sweep_id = w.id
  JOIN jobs j ON j.id = s.id
  LEFT JOIN results r ON r.job_id = j.id
  WHERE ?3 IS NULL
    OR (json_type(w.b, '$.scenario.ship') = 'text' AND json_extract(w.b, '$.scenario.ship') = ?3)
  GROUP BY w.id, w.created_ms, w.b
  HAVING ?4 IS NULL OR status = ?4
  ORDER BY w.created_ms DESC, w.id DESC LIMIT ?5)
ORDER BY created_ms DESC, id DESC LIMIT ?5