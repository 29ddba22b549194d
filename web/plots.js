// Small SVG plots of our own: line / area / band charts and colour scales. No library.

const NS = 'http://www.w3.org/2000/svg';

/** An SVG element with attributes (and optional children / text). */
export function el(name, attrs = {}, ...kids) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) {
    if (v !== undefined && v !== null) e.setAttribute(k, String(v));
  }
  for (const k of kids) {
    if (k == null) continue;
    e.append(typeof k === 'string' ? document.createTextNode(k) : k);
  }
  return e;
}

/** "23 min 40 s", "41 s", "1 h 02 min". */
export function fmtDuration(s) {
  if (s == null || !Number.isFinite(s)) return '–';
  s = Math.round(s);
  if (s < 60) return `${s} s`;
  const h = Math.floor(s / 3600), m = Math.floor((s % 3600) / 60), r = s % 60;
  if (h > 0) return `${h} h ${String(m).padStart(2, '0')} min`;
  return `${m} min ${String(r).padStart(2, '0')} s`;
}

/** "m:ss" for axes and the replay clock. */
export function fmtClock(s) {
  if (!Number.isFinite(s)) return '–';
  s = Math.round(s);
  const m = Math.floor(s / 60), r = s % 60;
  return `${m}:${String(r).padStart(2, '0')}`;
}

/** Round ticks over [lo, hi], about n of them. */
export function ticks(lo, hi, n = 5) {
  if (!(hi > lo)) return [lo];
  const raw = (hi - lo) / n;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((f) => f * mag).find((s) => s >= raw) ?? raw;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(+v.toFixed(10));
  return out;
}

/** Time ticks in seconds at 'nice' minute / second steps. */
function timeTicks(lo, hi, n = 6) {
  const span = hi - lo;
  const steps = [1, 2, 5, 10, 15, 30, 60, 120, 300, 600, 900, 1800, 3600];
  const step = steps.find((s) => span / s <= n) ?? 3600;
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi; v += step) out.push(v);
  return out;
}

/**
 * A chart frame: returns {svg, x, y, plot} where x/y map data to pixels.
 * opts: {width, height, xDomain, yDomain, xTime, yFormat, xLabel, yLabel}
 */
export function frame(opts) {
  const W = opts.width ?? 600, H = opts.height ?? 300;
  const m = { l: 62, r: opts.right ?? 16, t: 14, b: 46 };
  const [x0, x1] = opts.xDomain, [y0, y1] = opts.yDomain;
  const x = (v) => m.l + ((v - x0) / (x1 - x0 || 1)) * (W - m.l - m.r);
  const y = (v) => H - m.b - ((v - y0) / (y1 - y0 || 1)) * (H - m.t - m.b);
  const svg = el('svg', { viewBox: `0 0 ${W} ${H}`, xmlns: NS });
  const g = el('g');
  const xt = opts.xTime ? timeTicks(x0, x1) : ticks(x0, x1);
  for (const t of xt) {
    g.append(el('line', { class: 'grid', x1: x(t), x2: x(t), y1: m.t, y2: H - m.b }));
    g.append(el('text', { x: x(t), y: H - m.b + 19, 'text-anchor': 'middle' },
      opts.xTime ? fmtClock(t) : String(t)));
  }
  for (const t of ticks(y0, y1, 4)) {
    g.append(el('line', { class: 'grid', x1: m.l, x2: W - m.r, y1: y(t), y2: y(t) }));
    g.append(el('text', { x: m.l - 6, y: y(t) + 4, 'text-anchor': 'end' },
      opts.yFormat ? opts.yFormat(t) : String(t)));
  }
  g.append(el('line', { class: 'axis', x1: m.l, x2: W - m.r, y1: H - m.b, y2: H - m.b }));
  g.append(el('line', { class: 'axis', x1: m.l, x2: m.l, y1: m.t, y2: H - m.b }));
  if (opts.xLabel) g.append(el('text', { x: (m.l + W - m.r) / 2, y: H - 6, 'text-anchor': 'middle' }, opts.xLabel));
  if (opts.yLabel) {
    g.append(el('text', { x: 14, y: (m.t + H - m.b) / 2, 'text-anchor': 'middle',
      transform: `rotate(-90 14 ${(m.t + H - m.b) / 2})` }, opts.yLabel));
  }
  svg.append(g);
  const plot = el('g');
  svg.append(plot);
  return { svg, x, y, plot, W, H, m };
}

const path = (pts) => pts.map(([a, b], i) => `${i ? 'L' : 'M'}${a.toFixed(1)},${b.toFixed(1)}`).join('');

/** Density curve (x in seconds) with a filled area and optional vertical marks. */
export function densityChart(kde, marks = []) {
  const xs = kde.x, ds = kde.density;
  const xmin = Math.min(...xs), xmax = Math.max(...xs);
  const dmax = Math.max(...ds) || 1;
  // Density per minute reads better than per second.
  const f = frame({ xDomain: [xmin, xmax], yDomain: [0, dmax * 60 * 1.1], xTime: true,
    xLabel: 'evacuation time (min:s)', yLabel: 'density (1/min)',
    yFormat: (t) => (+t.toPrecision(3)).toString() });
  const pts = xs.map((v, i) => [f.x(v), f.y(ds[i] * 60)]);
  f.plot.append(el('path', { class: 'area', d: `${path(pts)}L${f.x(xmax)},${f.y(0)}L${f.x(xmin)},${f.y(0)}Z` }));
  f.plot.append(el('path', { class: 'line', d: path(pts) }));
  for (const mk of marks) {
    if (!(mk.x >= xmin && mk.x <= xmax)) continue;
    f.plot.append(el('line', { class: 'mark', x1: f.x(mk.x), x2: f.x(mk.x), y1: f.m.t, y2: f.H - f.m.b }));
    f.plot.append(el('text', { class: 'mark-label', x: f.x(mk.x) + 4, y: f.m.t + 12 }, mk.label));
  }
  return f.svg;
}

/** Each run's evacuation time as a mark on a time axis: what few runs show honestly
 * (a density from fewer than 10 invents a shape). Runs that left people aboard are
 * marked at the right edge, "not out". */
export function runMarks(times, incomplete = 0, marks = []) {
  const xs = times.filter((t) => Number.isFinite(t));
  const lo = Math.min(...xs, Infinity), hi = Math.max(...xs, -Infinity);
  const pad = xs.length ? Math.max(5, 0.1 * (hi - lo)) : 30;
  const xmin = xs.length ? Math.max(0, lo - pad) : 0, xmax = xs.length ? hi + pad : 60;
  const f = frame({ xDomain: [xmin, xmax], yDomain: [0, 1], xTime: true,
    xLabel: 'evacuation time (min:s), a mark per run', yLabel: 'runs', yFormat: () => '' });
  for (const t of xs) {
    f.plot.append(el('line', { class: 'run-mark', x1: f.x(t), x2: f.x(t), y1: f.y(0.2), y2: f.y(0.8) }));
  }
  if (incomplete > 0) {
    f.plot.append(el('text', { class: 'mark-label', x: f.W - f.m.r - 4, y: f.y(0.5), 'text-anchor': 'end' },
      `${incomplete} not out`));
  }
  for (const mk of marks) {
    if (!(mk.x >= xmin && mk.x <= xmax)) continue;
    f.plot.append(el('text', { class: 'mark-label', x: f.x(mk.x) + 4, y: f.m.t + 12 }, mk.label));
  }
  return f.svg;
}

/** Mean share evacuated (0–1) against time with a 5–95 % band; with `list` (the
 * summary's list: `heel_curve` [[t_s, heel_deg]] and the 5° marks) the heel drawn over
 * it, dashed, on a right axis in degrees. */
export function shareChart(share, marks = [], list = null) {
  const n = share.mean.length, dt = share.dt_s;
  const tmax = Math.max(dt * (n - 1), dt);
  const f = frame({ xDomain: [0, tmax], yDomain: [0, 1], xTime: true,
    xLabel: 'time since alarm (min:s)', yLabel: 'evacuated',
    yFormat: (t) => `${Math.round(t * 100)} %`, right: list ? 56 : 16 });
  if (list?.heel_curve?.length) {
    const top = Math.max(5, Math.ceil(Math.max(...list.heel_curve.map((p) => p[1])) / 5) * 5);
    const yh = (deg) => f.y(deg / top);
    const xr = f.W - f.m.r;
    for (const t of ticks(0, top, 4)) {
      f.plot.append(el('text', { class: 'list-label', x: xr + 6, y: yh(t) + 4 }, `${t}°`));
    }
    f.plot.append(el('line', { class: 'axis', x1: xr, x2: xr, y1: f.m.t, y2: f.H - f.m.b }));
    const pts = list.heel_curve.filter((p) => p[0] <= tmax).map(([t, h]) => [f.x(t), yh(h)]);
    if (pts.length > 1) f.plot.append(el('path', { class: 'list-line', d: path(pts) }));
    const ym = (f.m.t + f.H - f.m.b) / 2;
    f.plot.append(el('text', { class: 'list-label', x: f.W - 4, y: ym, 'text-anchor': 'middle',
      transform: `rotate(-90 ${f.W - 4} ${ym})` }, 'list'));
  }
  const lo = share.p05 ?? share.mean, hi = share.p95 ?? share.mean;
  const up = hi.map((v, i) => [f.x(i * dt), f.y(v)]);
  const down = lo.map((v, i) => [f.x(i * dt), f.y(v)]).reverse();
  f.plot.append(el('path', { class: 'band', d: `${path(up)}${path(down).replace(/^M/, 'L')}Z` }));
  f.plot.append(el('path', { class: 'line', d: path(share.mean.map((v, i) => [f.x(i * dt), f.y(v)])) }));
  for (const mk of marks) {
    if (!(mk.x >= 0 && mk.x <= tmax)) continue;
    f.plot.append(el('line', { class: 'mark', x1: f.x(mk.x), x2: f.x(mk.x), y1: f.m.t, y2: f.H - f.m.b }));
    f.plot.append(el('text', { class: 'mark-label', x: f.x(mk.x) - 4, y: f.H - f.m.b - 8, 'text-anchor': 'end' }, mk.label));
  }
  return f.svg;
}

/**
 * A damaged ship over time: heel and trim [°] on the left axis, sinkage [m] dashed on the
 * right, from the report's `damage.history` ({t_s, heel_deg, trim_deg, sinkage_m}), up to
 * `tmax` [s]; marks [{x, label}] as vertical lines (everyone out in 95 % of runs, the
 * critical heel reached).
 */
export function floodChart(history, tmax, marks = []) {
  const pts = history.filter((p) => p.t_s <= tmax);
  const last = history.find((p) => p.t_s > tmax);
  if (last) pts.push(last);
  // After the last point the ship holds where the flooding left her (an equilibrium).
  else if (pts.length && pts.at(-1).t_s < tmax) pts.push({ ...pts.at(-1), t_s: tmax });
  const deg = pts.flatMap((p) => [Math.abs(p.heel_deg), Math.abs(p.trim_deg)]);
  const top = Math.max(5, Math.ceil(Math.max(...deg, 0) / 5) * 5);
  const sink = Math.max(0.5, Math.ceil(Math.max(...pts.map((p) => Math.abs(p.sinkage_m)), 0) * 2) / 2);
  const neg = pts.some((p) => p.heel_deg < -0.05 || p.trim_deg < -0.05);
  const f = frame({ xDomain: [0, Math.max(tmax, 1)], yDomain: [neg ? -top : 0, top], xTime: true,
    xLabel: 'time since alarm (min:s)', yLabel: 'heel, trim (°)', yFormat: (t) => `${t}°`, right: 56 });
  const xr = f.W - f.m.r;
  const ys = (m) => f.y(((neg ? -top : 0) + (m / sink) * (neg ? 2 * top : top)));
  for (const t of ticks(0, sink, 4)) {
    f.plot.append(el('text', { class: 'list-label', x: xr + 6, y: ys(t) + 4 }, `${t} m`));
  }
  f.plot.append(el('line', { class: 'axis', x1: xr, x2: xr, y1: f.m.t, y2: f.H - f.m.b }));
  const line = (cls, get, label) => {
    const d = pts.map((p) => [f.x(Math.min(p.t_s, tmax)), get(p)]);
    if (d.length > 1) f.plot.append(el('path', { class: cls, d: path(d) }, el('title', {}, label)));
  };
  line('heel-line', (p) => f.y(p.heel_deg), 'heel (+ to starboard)');
  line('trim-line', (p) => f.y(p.trim_deg), 'trim (+ by the bow)');
  line('sinkage-line', (p) => ys(p.sinkage_m), 'sinkage at midships');
  const end = pts.at(-1);
  if (end) {
    const lab = (y, text, cls) => f.plot.append(el('text', { class: cls, x: xr - 4, y: y - 5, 'text-anchor': 'end' }, text));
    lab(f.y(end.heel_deg), 'heel', 'list-label');
    lab(f.y(end.trim_deg), 'trim', 'mark-label');
    lab(ys(end.sinkage_m), 'sinkage', 'mark-label');
  }
  for (const mk of marks) {
    if (!(mk.x >= 0 && mk.x <= tmax)) continue;
    f.plot.append(el('line', { class: 'mark', x1: f.x(mk.x), x2: f.x(mk.x), y1: f.m.t, y2: f.H - f.m.b }));
    // Labels right of their line, or left of it in the right third (kept on the chart).
    const left = f.x(mk.x) > f.m.l + (2 / 3) * (f.W - f.m.l - f.m.r);
    f.plot.append(el('text', { class: 'mark-label', x: f.x(mk.x) + (left ? -4 : 4), y: f.m.t + 12,
      'text-anchor': left ? 'end' : 'start' }, mk.label));
  }
  return f.svg;
}

/**
 * Arrival curves: people arrived at each place against time since the alarm, steps at
 * each arrival. curves: [{label, times (ascending, s), cls}]; marks as floodChart's.
 */
export function arrivalChart(curves, marks = []) {
  const tmax = Math.max(60, ...curves.flatMap((c) => c.times.slice(-1)), ...marks.map((m) => m.x));
  const top = Math.max(1, ...curves.map((c) => c.times.length));
  const f = frame({ xDomain: [0, tmax], yDomain: [0, top], xTime: true,
    xLabel: 'time since the alarm (min:s)', yLabel: 'people arrived' });
  f.svg.classList.add('arrivals');
  for (const c of curves) {
    if (!c.times.length) continue;
    const pts = [[f.x(0), f.y(0)]];
    c.times.forEach((t, i) => { pts.push([f.x(t), f.y(i)], [f.x(t), f.y(i + 1)]); });
    pts.push([f.x(tmax), f.y(c.times.length)]);
    f.plot.append(el('path', { class: `aline ${c.cls}`, d: path(pts) }, el('title', {}, `${c.label}: ${c.times.length}`)));
  }
  for (const mk of marks) {
    f.plot.append(el('line', { class: 'mark', x1: f.x(mk.x), x2: f.x(mk.x), y1: f.m.t, y2: f.H - f.m.b }));
    const left = f.x(mk.x) > f.m.l + (2 / 3) * (f.W - f.m.l - f.m.r);
    f.plot.append(el('text', { class: 'mark-label', x: f.x(mk.x) + (left ? -4 : 4), y: f.m.t + 12,
      'text-anchor': left ? 'end' : 'start' }, mk.label));
  }
  return f.svg;
}

/** Sequential colour ramp (pale yellow → orange → dark red), t in 0..1; perceptually ordered. */
export function heat(t) {
  t = Math.max(0, Math.min(1, t));
  const stops = [[255, 237, 160], [254, 178, 76], [240, 59, 32], [128, 0, 38]];
  const s = t * (stops.length - 1), i = Math.min(Math.floor(s), stops.length - 2), u = s - i;
  const c = stops[i].map((a, k) => Math.round(a + (stops[i + 1][k] - a) * u));
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}

/** Green (good) → amber → red (bad), t in 0..1, for tables of times. */
export function goodBad(t, dark = false) {
  t = Math.max(0, Math.min(1, t));
  // The same green → yellow → red, pale behind dark text by day, deep behind light text
  // at night (pastel cells glare in a dark bridge).
  const stops = dark ? [[24, 74, 44], [92, 78, 18], [120, 36, 28]] : [[199, 233, 192], [255, 237, 160], [252, 146, 114]];
  const s = t * (stops.length - 1), i = Math.min(Math.floor(s), stops.length - 2), u = s - i;
  const c = stops[i].map((a, k) => Math.round(a + (stops[i + 1][k] - a) * u));
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}

/**
 * Polar diagram of the 95th-percentile evacuation time against the wave heading, one
 * line per speed: heading off the bow as the angle (0° head seas at the top, 90° waves
 * from starboard on the right, as the compass of the Ask form), p95 as the distance from
 * the centre (rings labelled in min:s; the centre is the lowest ring, not zero), each
 * point's 95 % interval as a radial bar, the best option ringed.
 * series: [{label, points: [{heading_deg, p95_s, ci95: [lo, hi] | null, status}]}]; a
 * done point without p95_s is "not reached", marked open outside the outer ring.
 * best: {speed_kn, heading_deg} or null; bestSeries: index of the best's series.
 * minSpan [s]: the rings span at least this (as the sweep table's colours, three times
 * the advice's tolerance), so a 1–6 s spread the advice calls no difference is not drawn
 * across the whole radius. current: {series, heading_deg}, the present course, squared
 * and labelled "now".
 */
export function polarChart(series, best, bestSeries, { minSpan = 0, current = null } = {}) {
  const W = 460, H = 460, cx = W / 2, cy = H / 2 + 4, R = 170, R0 = 26;
  const vals = [];
  for (const s of series) {
    for (const p of s.points) {
      if (p.p95_s == null) continue;
      vals.push(p.p95_s);
      if (p.ci95?.[0] != null) vals.push(p.ci95[0]);
      if (p.ci95?.[1] != null) vals.push(p.ci95[1]);
    }
  }
  const svg = el('svg', { viewBox: `0 0 ${W} ${H + 40}`, xmlns: NS, class: 'polar' });
  if (!vals.length) {
    svg.append(el('text', { x: cx, y: cy, 'text-anchor': 'middle' }, 'No finished options yet'));
    return svg;
  }
  let lo = Math.min(...vals), hi = Math.max(...vals);
  if (!(hi > lo)) { lo -= 5; hi += 5; }
  if (hi - lo < minSpan) {
    const mid = (lo + hi) / 2;
    lo = Math.max(0, mid - minSpan / 2);
    hi = lo + minSpan;
  }
  // Rings at round steps: whole seconds or minutes, tenths when the options lie closer.
  const rt = hi - lo >= 8 ? timeTicks(lo, hi, 4) : ticks(lo, hi, 4);
  const step = rt.length > 1 ? rt[1] - rt[0] : Math.max(hi - lo, 1e-3);
  const rmin = Math.floor(lo / step + 1e-9) * step, rmax = Math.max(Math.ceil(hi / step - 1e-9) * step, rmin + step);
  const digits = step >= 1 ? 0 : step >= 0.1 ? 1 : 2;
  const ringLabel = (v) => (v >= 60 && step >= 1 ? fmtClock(v) : `${v.toFixed(digits)} s`);
  const rad = (v) => R0 + ((v - rmin) / (rmax - rmin || 1)) * (R - R0);
  const at = (h, v) => {
    const a = (h * Math.PI) / 180, r = rad(v);
    return [cx + r * Math.sin(a), cy - r * Math.cos(a)];
  };
  const g = el('g', { class: 'polar-grid' });
  for (let k = 0, v = rmin; v <= rmax + step * 1e-6 && k < 12; k++, v = rmin + k * step) {
    g.append(el('circle', { class: 'grid', cx, cy, r: rad(v), fill: 'none' }));
    g.append(el('text', { class: 'ring-label', x: cx + 3, y: cy - rad(v) - 2 }, ringLabel(v)));
  }
  for (let h = 0; h < 360; h += 30) {
    const a = (h * Math.PI) / 180;
    g.append(el('line', { class: 'grid', x1: cx + R0 * Math.sin(a), y1: cy - R0 * Math.cos(a), x2: cx + R * Math.sin(a), y2: cy - R * Math.cos(a) }));
    const lx = cx + (R + 16) * Math.sin(a), ly = cy - (R + 16) * Math.cos(a) + 4;
    g.append(el('text', { x: lx, y: ly, 'text-anchor': 'middle' }, `${h}°`));
  }
  g.append(el('text', { class: 'dir', x: cx, y: cy - R - 30, 'text-anchor': 'middle' }, 'head seas'));
  g.append(el('text', { class: 'dir', x: W - 4, y: cy - 12, 'text-anchor': 'end' }, 'starboard'));
  g.append(el('text', { class: 'dir', x: 4, y: cy - 12 }, 'port'));
  g.append(el('text', { class: 'dir', x: cx, y: cy + R + 34, 'text-anchor': 'middle' }, 'following seas'));
  // The ship, bow up, at the centre.
  g.append(el('path', { class: 'hull', d: `M${cx},${cy - 18} C${cx + 6},${cy - 9} ${cx + 6},${cy - 3} ${cx + 6},${cy + 14} L${cx - 6},${cy + 14} C${cx - 6},${cy - 3} ${cx - 6},${cy - 9} ${cx},${cy - 18}Z` }));
  svg.append(g);
  series.forEach((s, si) => {
    const pts = s.points.filter((p) => p.p95_s != null).sort((a, b) => a.heading_deg - b.heading_deg);
    const grp = el('g', { class: `series s${si % 5}`, 'data-speed': s.label });
    if (pts.length > 1) {
      grp.append(el('path', { class: 'pline', d: pts.map((p, i) => { const [x, y] = at(p.heading_deg, p.p95_s); return `${i ? 'L' : 'M'}${x.toFixed(1)},${y.toFixed(1)}`; }).join('') }));
    }
    // A finished option whose p95 is not reached (too many runs left people aboard):
    // an open mark outside the outer ring, never a point at some time it does not have.
    for (const p of s.points.filter((q) => q.p95_s == null && q.status === 'done')) {
      const a = (p.heading_deg * Math.PI) / 180, r = R + 6;
      const x = cx + r * Math.sin(a), y = cy - r * Math.cos(a);
      grp.append(el('circle', { class: 'pt not-reached', cx: x, cy: y, r: 5 },
        el('title', {}, `${s.label}, waves ${p.heading_deg}° off the bow: p95 not reached (people left aboard in too many runs)`)));
    }
    for (const p of pts) {
      if (p.ci95?.[0] != null && p.ci95?.[1] != null) {
        const [x1, y1] = at(p.heading_deg, p.ci95[0]), [x2, y2] = at(p.heading_deg, p.ci95[1]);
        grp.append(el('line', { class: 'ci', x1, y1, x2, y2 }));
      }
      const [x, y] = at(p.heading_deg, p.p95_s);
      grp.append(el('circle', { class: 'pt', cx: x, cy: y, r: 4 },
        el('title', {}, `${s.label}, waves ${p.heading_deg}° off the bow: p95 ${fmtDuration(p.p95_s)}`
          + (p.ci95?.[0] != null ? ` (95 % CI ${fmtDuration(p.ci95[0])}–${fmtDuration(p.ci95[1])})` : ''))));
      if (current && si === current.series && p.heading_deg === current.heading_deg) {
        grp.append(el('rect', { class: 'current-mark', x: x - 9, y: y - 9, width: 18, height: 18 }));
        grp.append(el('text', { class: 'best-label', x: x - 13, y: y + 20, 'text-anchor': 'end' }, 'now'));
      }
      if (best && si === bestSeries && p.heading_deg === best.heading_deg) {
        grp.append(el('circle', { class: 'best-ring', cx: x, cy: y, r: 10 }));
        grp.append(el('text', { class: 'best-label', x: x + 13, y: y - 8 }, 'best'));
      }
    }
    svg.append(grp);
  });
  // Legend: one swatch per speed.
  const leg = el('g', { class: 'polar-legend' });
  series.forEach((s, si) => {
    const x = 10 + si * 90, y = H + 28;
    leg.append(el('g', { class: `series s${si % 5}` },
      el('line', { class: 'pline', x1: x, y1: y - 4, x2: x + 24, y2: y - 4 }),
      el('circle', { class: 'pt', cx: x + 12, cy: y - 4, r: 4 })));
    leg.append(el('text', { x: x + 30, y }, s.label));
  });
  svg.append(leg);
  return svg;
}
