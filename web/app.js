// The crew dashboard: ask (scenario form, live job), answer (report, deck plan, replay),
// compare (sweep over speed × heading). Talks only to /api/v1.

import { el, fmtDuration, fmtClock, densityChart, runMarks, shareChart, goodBad, polarChart, floodChart, arrivalChart } from './plots.js';
import { DeckView, legend, splitFrames } from './deck.js';

const API = '/api/v1';
const $ = (id) => document.getElementById(id);

// ------------------------------------------------------------------ utilities

async function api(path, opts = {}) {
  const res = await fetch(API + path, {
    ...opts,
    // A string body is JSON; a FormData body gets its multipart type from the browser.
    headers: { Accept: 'application/json', ...(typeof opts.body === 'string' ? { 'Content-Type': 'application/json' } : {}), ...opts.headers },
  });
  let body = null;
  const text = await res.text();
  try { body = text ? JSON.parse(text) : null; } catch { body = { message: text }; }
  if (!res.ok) {
    const err = new Error(body?.message ?? `${res.status} ${res.statusText}`);
    err.status = res.status;
    err.field = body?.field ?? null;
    err.code = body?.error ?? null;
    err.problems = body?.problems ?? null;
    throw err;
  }
  return body;
}

const num = (input) => (input.value.trim() === '' ? null : Number(input.value));
const list = (s) => s.split(/[,;\s]+/).filter(Boolean).map(Number);

// ------------------------------------------------------------------ theme

function initTheme() {
  const btn = $('theme-toggle');
  const sync = () => {
    const dark = document.documentElement.dataset.theme === 'dark';
    btn.setAttribute('aria-pressed', String(dark));
    btn.textContent = dark ? 'Day view' : 'Night watch';
    btn.title = dark ? 'Switch to the light theme' : 'Switch to the dark theme for night watch';
  };
  btn.addEventListener('click', () => {
    const t = document.documentElement.dataset.theme === 'dark' ? 'light' : 'dark';
    document.documentElement.dataset.theme = t;
    try { localStorage.setItem('shipevac-theme', t); } catch { /* private mode */ }
    sync();
  });
  sync();
}

// ------------------------------------------------------------------ compass

function headingWords(h) {
  const a = ((h % 360) + 360) % 360;
  const side = a > 0 && a < 180 ? 'starboard' : a > 180 ? 'port' : '';
  const off = a > 180 ? 360 - a : a;
  if (off < 15) return 'head seas';
  if (off > 165) return 'following seas';
  if (off >= 75 && off <= 105) return `beam seas from ${side}`;
  return off < 90 ? `${side} bow seas` : `${side} quarter seas`;
}

function initCompass() {
  const svg = $('compass'), input = $('f-heading');
  svg.append(
    el('defs', {}, el('marker', { id: 'arrowhead', viewBox: '0 0 10 10', refX: 6, refY: 5, markerWidth: 5, markerHeight: 5, orient: 'auto-start-reverse' },
      el('path', { d: 'M0,0L10,5L0,10Z' }))),
    el('circle', { class: 'ring', r: 54 }),
  );
  for (let a = 0; a < 360; a += 30) {
    const r = (a * Math.PI) / 180;
    svg.append(el('line', { class: 'tick', x1: 48 * Math.sin(r), y1: -48 * Math.cos(r), x2: 54 * Math.sin(r), y2: -54 * Math.cos(r) }));
  }
  svg.append(el('text', { class: 'lbl', x: 0, y: -41 }, '0'), el('text', { class: 'lbl', x: 41, y: 0 }, '90'),
    el('text', { class: 'lbl', x: 0, y: 42 }, '180'), el('text', { class: 'lbl', x: -40, y: 0 }, '270'));
  // Ship, bow up.
  svg.append(el('path', { class: 'hull', d: 'M0,-30 C8,-18 8,-6 8,22 L-8,22 C-8,-6 -8,-18 0,-30Z' }));
  const wave = el('line', { class: 'wave' });
  const knob = el('circle', { class: 'knob', r: 6 });
  svg.append(wave, knob);

  const draw = () => {
    const h = Number(input.value);
    const ok = Number.isFinite(h);
    const r = ((ok ? h : 0) * Math.PI) / 180;
    const sx = Math.sin(r), cy = -Math.cos(r);
    wave.setAttribute('x1', 50 * sx); wave.setAttribute('y1', 50 * cy);
    wave.setAttribute('x2', 33 * sx); wave.setAttribute('y2', 33 * cy);
    knob.setAttribute('cx', 50 * sx); knob.setAttribute('cy', 50 * cy);
    const words = ok ? headingWords(h) : '';
    $('heading-words').textContent = ok ? `Waves from ${h}° off the bow: ${words}` : '';
    svg.setAttribute('aria-valuenow', ok ? String(h) : '0');
    svg.setAttribute('aria-valuetext', ok ? `${h}° off the bow, ${words}` : 'not set');
  };
  const set = (h) => { input.value = String(Math.round(((h % 360) + 360) % 360)); draw(); clearError('heading_deg'); };
  const fromPointer = (ev) => {
    const b = svg.getBoundingClientRect();
    const x = ev.clientX - (b.left + b.width / 2), y = ev.clientY - (b.top + b.height / 2);
    const a = (Math.atan2(x, -y) * 180) / Math.PI;
    set(Math.round(a / 5) * 5);
  };
  let dragging = false;
  svg.addEventListener('pointerdown', (ev) => { dragging = true; svg.setPointerCapture(ev.pointerId); fromPointer(ev); });
  svg.addEventListener('pointermove', (ev) => { if (dragging) fromPointer(ev); });
  svg.addEventListener('pointerup', () => { dragging = false; });
  svg.addEventListener('keydown', (ev) => {
    const h = Number(input.value) || 0;
    const step = ev.shiftKey ? 1 : 5;
    const keys = { ArrowRight: step, ArrowUp: step, ArrowLeft: -step, ArrowDown: -step, PageUp: 45, PageDown: -45 };
    if (ev.key in keys) { set(h + keys[ev.key]); ev.preventDefault(); }
    else if (ev.key === 'Home') { set(0); ev.preventDefault(); }
  });
  input.addEventListener('input', draw);
  draw();
}

// ------------------------------------------------------------------ errors by field

function fieldBox(prefix, field) {
  // "speeds_kn[2]" → "speeds_kn"; "population.count" → itself, else "population".
  let f = String(field).replace(/\[\d+\]/g, '');
  while (f) {
    const e = document.getElementById(`${prefix}${f}`);
    if (e) return e;
    const i = f.lastIndexOf('.');
    if (i < 0) break;
    f = f.slice(0, i);
  }
  return null;
}

function clearErrors(form) {
  for (const e of form.querySelectorAll('.err')) e.textContent = '';
  for (const f of form.querySelectorAll('.invalid')) f.classList.remove('invalid');
  for (const i of form.querySelectorAll('[aria-invalid]')) i.removeAttribute('aria-invalid');
  const fe = form.querySelector('.form-error');
  fe.hidden = true; fe.textContent = '';
}

function clearError(field) {
  const e = $(`e-${field}`);
  if (e) { e.textContent = ''; e.closest('.field')?.classList.remove('invalid'); }
}

/** The service's message in the officer's words where it speaks the parser's
 * ("invalid type: null, expected f64 at line 1 column 66" for an empty box). */
function plainMessage(err) {
  const m = String(err.message).replace(/ at line \d+ column \d+$/, '');
  if (/^invalid type: null/.test(m)) return 'enter a number here';
  if (/expected (u8|u16|u32|u64|usize|i32|i64)$/.test(m)) return 'enter a whole number here';
  if (/^invalid type: .*expected f64$/.test(m)) return 'enter a number here';
  if (err.field === 'trajectories.dt_s' && /over the budget/.test(m)) {
    return `${m}: record the replay less often (a longer interval) or ask for fewer people`;
  }
  return m;
}

/** Show a server error next to its field (or at the top of the form). */
function showError(form, prefix, err) {
  const box = err.field ? fieldBox(prefix, err.field) : null;
  err = { ...err, message: plainMessage(err) };
  if (box) {
    box.textContent = err.message;
    const field = box.closest('.field');
    field?.classList.add('invalid');
    const input = field?.querySelector('input, select');
    if (input) { input.setAttribute('aria-invalid', 'true'); input.focus(); }
    if (box.closest('[hidden]')) box.closest('[hidden]').hidden = false;
  } else {
    const fe = form.querySelector('.form-error');
    fe.textContent = err.field && !err.message.startsWith(err.field) ? `${err.field}: ${err.message}` : err.message;
    fe.hidden = false;
    fe.focus?.();
  }
}

// ------------------------------------------------------------------ ask

let ships = [];
const shipCache = new Map();

async function loadShips() {
  const sel = $('f-ship');
  try {
    const r = await api('/ships');
    ships = r.ships;
    sel.replaceChildren(...ships.map((s) => {
      const o = document.createElement('option');
      o.value = s.id; o.textContent = `${s.name}${s.source === 'uploaded' ? ' (uploaded)' : ''}`;
      return o;
    }));
  } catch (e) {
    $('e-ship').textContent = `Could not load the list of ships: ${e.message}`;
  }
}

async function shipGeometry(id) {
  if (!shipCache.has(id)) shipCache.set(id, api(`/ships/${encodeURIComponent(id)}`));
  return shipCache.get(id);
}

function seaMode() {
  return document.querySelector('input[name="sea_mode"]:checked').value;
}

function seaFromForm() {
  const mode = seaMode();
  if (mode === 'points') return { points: Number($('f-points').value) };
  if (mode === 'hs') return { hs_m: num($('f-hs')), tp_s: num($('f-tp')) };
  const stored = $('f-record-stored').value;
  if (stored) return { record: { id: stored }, extend: $('f-record-extend').value };
  const record = { csv: $('f-record').value };
  const name = $('f-record-name').value.trim();
  if (name) record.name = name;
  return { record, extend: $('f-record-extend').value };
}

function listMode() {
  return document.querySelector('input[name="list_mode"]:checked').value;
}

/** The list: a steady heel and trim, a heel growing at a rate (a flooding ship), or a
 * breach of the ship's subdivision whose flooding gives the list over time. */
function listFromForm() {
  if (listMode() === 'steady') return { heel_deg: num($('f-heel')), trim_deg: num($('f-trim')) };
  if (listMode() === 'damage') {
    const damage = { breach: $('f-breach').value, critical_heel_deg: num($('f-critical-heel')) };
    const after = num($('f-alarm-after'));
    if (after != null && after !== 0) damage.alarm_after_s = after * 60;
    return { damage };
  }
  return {
    list: {
      initial_heel_deg: num($('f-heel0')),
      heel_rate_deg_per_min: num($('f-heel-rate')),
      final_heel_deg: num($('f-heel1')),
    },
  };
}

/** The chosen ship's breaches in the damage box; the damage option is offered only
 * when the ship has a subdivision with breaches. */
async function refreshBreaches(keep) {
  const id = $('f-ship').value;
  const sel = $('f-breach'), hint = $('damage-hint');
  let breaches = [];
  try {
    breaches = (await shipGeometry(id)).ship?.subdivision?.breaches ?? [];
  } catch { /* the ship list reports a ship that cannot be loaded */ }
  if ($('f-ship').value !== id) return; // another ship was chosen meanwhile
  const want = keep ?? sel.value;
  sel.replaceChildren(...breaches.map((b) => {
    const o = document.createElement('option');
    o.value = b.id; o.textContent = b.name ? `${b.name} (${b.id})` : b.id;
    return o;
  }));
  if (breaches.some((b) => b.id === want)) sel.value = want;
  $('f-list-damage').disabled = !breaches.length;
  hint.textContent = breaches.length
    ? 'The list, trim and sinkage come from the flooding through the breach, the water on the decks slows and stops people, and she rolls at her damaged GM.'
    : 'This ship has no subdivision with breaches (see docs/ship-format.md, "Subdivision"): choose the built-in ship for its damage cases.';
  if (!breaches.length && listMode() === 'damage') setListMode('steady');
}

function setListMode(mode) {
  const radio = document.querySelector(`input[name="list_mode"][value="${mode}"]`);
  radio.checked = true;
  radio.dispatchEvent(new Event('change', { bubbles: true }));
}

function scenarioFromForm() {
  const sea = seaFromForm();
  const sc = {
    ship: $('f-ship').value,
    sea,
    speed_kn: num($('f-speed')),
    heading_deg: num($('f-heading')),
    ...listFromForm(),
    population: { count: num($('f-count')), response: $('f-response').value },
    replications: num($('f-reps')),
    seed: num($('f-seed')),
  };
  // Replay of run 1 — only when there is a run 1, so a bad replication count is reported
  // as such rather than as a bad replay request.
  if ($('f-replay').checked && sc.replications >= 1) sc.trajectories = { replication: 0, dt_s: num($('f-replay-dt')) };
  return sc;
}

/** Put a stored scenario's inputs back in the form, to change one and ask again. What
 * the form cannot hold (an inline ship, groups of people, auto replications) stays as it
 * is, and the note says so. */
function fillForm(sc, id) {
  const kept = [];
  const set = (el, v) => {
    if (v == null) return;
    $(el).value = String(v);
    $(el).dispatchEvent(new Event('input', { bubbles: true }));
  };
  if (typeof sc.ship === 'string' && [...$('f-ship').options].some((o) => o.value === sc.ship)) $('f-ship').value = sc.ship;
  else kept.push('ship');
  const sea = sc.sea ?? {};
  const mode = sea.points != null ? 'points' : sea.hs_m != null ? 'hs' : sea.record ? 'record' : null;
  if (mode) {
    const radio = document.querySelector(`input[name="sea_mode"][value="${mode}"]`);
    radio.checked = true;
    radio.dispatchEvent(new Event('change', { bubbles: true }));
  }
  if (mode === 'points') $('f-points').value = String(sea.points);
  if (mode === 'hs') { set('f-hs', sea.hs_m); set('f-tp', sea.tp_s); }
  if (mode === 'record') {
    const rid = typeof sea.record === 'string' ? sea.record : sea.record.id;
    if (rid && [...$('f-record-stored').options].some((o) => o.value === rid)) {
      chooseRecord(rid);
    } else if (sea.record.csv) {
      chooseRecord('');
      set('f-record', sea.record.csv);
      $('f-record-name').value = sea.record.name ?? '';
    } else kept.push('motion record');
    if (sea.extend) $('f-record-extend').value = sea.extend;
  }
  set('f-speed', sc.speed_kn);
  set('f-heading', sc.heading_deg);
  const l = sc.list;
  if (sc.damage) {
    setListMode('damage');
    refreshBreaches(sc.damage.breach);
    set('f-critical-heel', sc.damage.critical_heel_deg ?? 20);
    set('f-alarm-after', (sc.damage.alarm_after_s ?? 0) / 60);
  } else if (l?.heel_rate_deg_per_min != null) {
    setListMode('growing');
    set('f-heel0', l.initial_heel_deg);
    set('f-heel-rate', l.heel_rate_deg_per_min);
    set('f-heel1', l.final_heel_deg);
  } else {
    setListMode('steady');
    if (l?.points) kept.push('list points');
    set('f-heel', sc.heel_deg ?? 0);
    set('f-trim', sc.trim_deg ?? 0);
  }
  if (sc.population?.count != null) {
    set('f-count', sc.population.count);
    if (sc.population.response) $('f-response').value = sc.population.response;
  } else kept.push('people');
  if (typeof sc.replications === 'number') set('f-reps', sc.replications);
  else kept.push('replications');
  set('f-seed', sc.seed);
  $('f-replay').checked = Boolean(sc.trajectories);
  if (sc.trajectories?.dt_s != null) set('f-replay-dt', sc.trajectories.dt_s);
  // The form now holds the shown answer's inputs: that answer is theirs.
  if (id === answeredId) {
    answeredForm = formSnapshot();
    markStale(false);
  }
  const note = $('ask-filled');
  note.hidden = false;
  note.textContent = `The inputs of scenario ${id} are in the form: change what you want to try and ask.`
    + (kept.length ? ` Not taken (the form cannot hold them): ${kept.join(', ')}.` : '');
  $('ask').scrollIntoView({ block: 'start' });
  $('f-speed').focus({ preventScroll: true });
}

let currentJob = null; // {id, source}

function showJob(id, status, progress, text) {
  $('job').hidden = false;
  const b = $('job-status');
  b.textContent = status; b.className = `badge ${status}`;
  $('job-progress').value = progress ?? 0;
  $('job-text').textContent = text ?? `Job ${id}: ${Math.round((progress ?? 0) * 100)} %`;
  $('cancel').hidden = !(status === 'queued' || status === 'running');
}

function followJob(id) {
  currentJob?.source?.close();
  const job = { id, source: null, timer: null };
  currentJob = job;
  const onState = (ev) => {
    if (currentJob !== job) return;
    const label = ev.status === 'queued' ? `Job ${id} is waiting for a worker…`
      : ev.status === 'running' ? `Simulating: ${Math.round(ev.progress * 100)} % of the runs done`
      : ev.status === 'done' ? 'Done — loading the result…'
      : ev.status === 'cancelled' ? 'Cancelled.'
      : `Failed: ${ev.error ?? 'no message'}`;
    showJob(id, ev.status, ev.progress, label);
    if (ev.status === 'done' || ev.status === 'failed' || ev.status === 'cancelled') {
      job.source?.close(); clearInterval(job.timer);
      $('submit').disabled = false;
      loadHistory(true);
      loadRecords();
      if (ev.status === 'done') {
        loadResult(id).then(() => {
          if (currentJob === job) {
            $('job-text').textContent = 'Done. The answer is below.';
            // The officer asked and waited: bring the answer into view.
            $('answer')?.scrollIntoView({ block: 'start' });
          }
        });
      }
    }
  };
  if ('EventSource' in window) {
    const src = new EventSource(`${API}/jobs/${id}/events`);
    job.source = src;
    const handle = (m) => { try { onState(JSON.parse(m.data)); } catch { /* keep-alive */ } };
    src.addEventListener('progress', handle);
    src.addEventListener('end', handle);
    src.onerror = () => {
      // The stream closes after the final event; if it broke earlier, poll instead.
      src.close();
      if (currentJob === job && !job.timer) {
        job.timer = setInterval(async () => {
          try { onState(await api(`/jobs/${id}`)); } catch { /* link down: keep trying */ }
        }, 1500);
      }
    };
  } else {
    job.timer = setInterval(async () => onState(await api(`/jobs/${id}`)), 1000);
  }
}

function initAsk() {
  const form = $('scenario-form');
  for (const r of document.querySelectorAll('input[name="sea_mode"]')) {
    r.addEventListener('change', () => {
      const m = seaMode();
      $('sea-points-box').hidden = m !== 'points';
      $('sea-hs-box').hidden = m !== 'hs';
      $('sea-record-box').hidden = m !== 'record';
    });
  }
  for (const r of document.querySelectorAll('input[name="list_mode"]')) {
    r.addEventListener('change', () => {
      $('list-steady-box').hidden = listMode() !== 'steady';
      $('list-growing-box').hidden = listMode() !== 'growing';
      $('list-damage-box').hidden = listMode() !== 'damage';
    });
  }
  $('f-ship').addEventListener('change', () => refreshBreaches());
  initRecord();
  initShipUpload();
  // A user's edit after an answer is shown marks that answer as not theirs any more.
  const edited = () => {
    if (!$('answer-body').hidden) markStale(formSnapshot() !== answeredForm);
  };
  form.addEventListener('input', edited);
  form.addEventListener('change', edited);
  form.addEventListener('input', (ev) => {
    const f = ev.target.closest('.field');
    if (f?.classList.contains('invalid')) {
      f.classList.remove('invalid');
      for (const e of f.querySelectorAll('.err')) e.textContent = '';
      ev.target.removeAttribute('aria-invalid');
    }
  });
  form.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    submittedForm = formSnapshot();
    clearErrors(form);
    $('ask-filled').hidden = true;
    const sc = scenarioFromForm();
    $('submit').disabled = true;
    try {
      const r = await api('/scenarios', {
        method: 'POST', body: JSON.stringify(sc),
        headers: { 'Idempotency-Key': `web-${Date.now()}-${Math.random().toString(36).slice(2)}` },
      });
      showJob(r.id, r.status, 0, `Job ${r.id} queued`);
      followJob(r.id);
      loadHistory(true);
    } catch (e) {
      $('submit').disabled = false;
      showError(form, 'e-', e);
    }
  });
  $('cancel').addEventListener('click', async () => {
    if (!currentJob) return;
    try {
      const j = await api(`/jobs/${currentJob.id}`, { method: 'DELETE' });
      showJob(j.id, j.status, j.progress, 'Cancelling…');
    } catch (e) {
      $('job-text').textContent = e.message;
    }
  });
}

// ------------------------------------------------------------------ measured motion

/** What the pasted record looks like, before the server reads it properly. */
function describeRecord(text) {
  const lines = text.split(/\r?\n/).map((l) => l.trim()).filter((l) => l && !l.startsWith('#'));
  if (lines.length < 2) return lines.length ? 'Only a header so far.' : '';
  const sep = lines[0].includes(';') ? ';' : lines[0].includes('\t') ? '\t' : ',';
  const cols = lines[0].split(sep).map((c) => c.trim());
  const ti = cols.findIndex((c) => /^(t|t_s|time|time_s)$/i.test(c));
  let span = '';
  if (ti >= 0) {
    const t0 = Number(lines[1].split(sep)[ti]), t1 = Number(lines[lines.length - 1].split(sep)[ti]);
    if (Number.isFinite(t0) && Number.isFinite(t1) && t1 > t0) span = `, ${fmtDuration(t1 - t0)} long`;
  }
  return `${lines.length - 1} rows${span}; columns: ${cols.join(', ')}. The server checks units, rate, spikes and gaps.`;
}

/** Choose a stored motion record by id ('' for a new one pasted or loaded). */
function chooseRecord(id) {
  $('f-record-stored').value = id;
  $('record-new').hidden = Boolean(id);
  clearError('sea.record');
  clearError('sea.record.id');
}

/** The stored motion records (id, name, summary), as the service listed them last. */
let motionRecords = [];

/** The stored motion records, newest first, in the record box's list. */
async function loadRecords() {
  let list;
  try {
    list = (await api('/motion-records')).motion_records ?? [];
  } catch {
    return; // the list is a convenience: pasting still works
  }
  motionRecords = list;
  const sel = $('f-record-stored');
  const keep = sel.value;
  sel.replaceChildren(sel.options[0], ...list.slice().reverse().map((r) => {
    const o = document.createElement('option');
    o.value = r.id;
    o.textContent = `${r.name} · ${fmtDuration(r.duration_s)}, ${r.rows} rows · ${r.id}`;
    return o;
  }));
  sel.value = list.some((r) => r.id === keep) ? keep : '';
  $('record-new').hidden = Boolean(sel.value);
}

function initRecord() {
  $('f-record-stored').addEventListener('change', (ev) => chooseRecord(ev.target.value));
  const area = $('f-record');
  const info = () => { $('record-info').textContent = describeRecord(area.value); };
  area.addEventListener('input', info);
  $('f-record-file').addEventListener('change', async (ev) => {
    const f = ev.target.files?.[0];
    if (!f) return;
    area.value = await f.text();
    if (!$('f-record-name').value.trim()) $('f-record-name').value = f.name.replace(/\.[^.]+$/, '');
    clearError('sea.record');
    info();
  });
}

// ------------------------------------------------------------------ own ship

let previewView = null;
/** The drawing last chosen, sent again when its units are changed. */
let lastDrawing = null;

const isDrawing = (f) => /\.dxf$/i.test(f.name) || /dxf/i.test(f.type);

function initShipUpload() {
  $('f-ship-file').addEventListener('change', async (ev) => {
    const f = ev.target.files?.[0];
    if (!f) return;
    lastDrawing = isDrawing(f) ? f : null;
    $('ship-units-box').hidden = !lastDrawing;
    await uploadShip(f);
  });
  $('f-ship-units').addEventListener('change', async () => {
    if (lastDrawing) await uploadShip(lastDrawing);
  });
  $('f-ship').addEventListener('change', () => clearError('ship'));
}

/** A drawing's problem, as the server says it: `FILE: layer L, handle H at (X, Y) (PATH): WHAT`. */
const DRAWING_PROBLEM = /^(.*?): layer (.*?), handle ([0-9A-Fa-f]+) at \(([^,]+), ([^)]+)\)(?: \(([^)]*)\))?: ([\s\S]*)$/;

/** One problem as a list item: where (the path, or the drawing's layer, handle and
 * coordinates), then what. */
function problemItem(p) {
  const li = document.createElement('li');
  const code = (t) => { const c = document.createElement('code'); c.textContent = t; return c; };
  const m = DRAWING_PROBLEM.exec(String(p.message ?? ''));
  if (m) {
    const [, , layer, handle, x, y, , what] = m;
    li.className = 'drawing';
    li.append(code(`layer ${layer}`), ' ', code(`handle ${handle}`), ` at (${x}, ${y}): ${what}`);
    return li;
  }
  // The server's message may repeat the path in front; show it once.
  const msg = String(p.message ?? '').replace(new RegExp(`^${(p.path || '').replace(/[.*+?^${}()|[\]\\]/g, '\\$&')}:\\s*`), '');
  li.append(code(p.path || '$'), ` ${msg}`);
  return li;
}

/** POST a ship file (JSON) or a drawing (DXF, as a form with its units when chosen); list
 * every problem with where it is, or draw the decks and select the ship. */
async function uploadShip(file) {
  const fileName = file.name;
  const status = $('ship-upload-status'), list = $('ship-problems'), prev = $('ship-preview');
  list.replaceChildren(); list.hidden = true; prev.hidden = true;
  status.textContent = `Checking ${fileName}…`;
  status.className = 'hint';
  let body;
  if (isDrawing(file)) {
    body = new FormData();
    body.append('file', file, fileName);
    const units = $('f-ship-units').value;
    if (units) body.append('units', units);
  } else {
    body = await file.text();
  }
  let r;
  try {
    r = await api('/ships', { method: 'POST', body });
  } catch (e) {
    status.className = 'err';
    const problems = e.problems?.length ? e.problems : [{ path: e.field ?? '$', message: e.message }];
    status.textContent = `${fileName} was not accepted: ${problems.length} problem${problems.length > 1 ? 's' : ''}.`;
    if (problems.some((p) => p.path === 'units')) {
      status.textContent += ' Choose the drawing’s units below.';
      $('ship-units-box').hidden = false;
      $('f-ship-units').focus();
    }
    list.replaceChildren(...problems.map(problemItem));
    list.hidden = false;
    return;
  }
  shipCache.delete(r.id);
  await loadShips();
  historyShips();
  $('f-ship').value = r.id;
  refreshBreaches();
  status.className = 'hint ok';
  status.textContent = `Accepted: “${r.name}” is stored as ${r.id} and chosen in the Ship list above.`;
  try {
    const g = await shipGeometry(r.id);
    prev.hidden = false;
    previewView = new DeckView(prev);
    previewView.layout = 'all';
    previewView.setShip(g.ship);
    previewView.show(g.ship.decks[0]?.id);
    prev.dataset.decks = String(g.ship.decks.length);
  } catch (e) {
    status.textContent += ` (could not draw it: ${e.message})`;
  }
}

// ------------------------------------------------------------------ answer

const deckView = { view: null, replay: null };

function statsTable(t, rows) {
  t.replaceChildren(...rows.map(([k, v]) => {
    const tr = document.createElement('tr');
    const th = document.createElement('th'); th.scope = 'row'; th.textContent = k;
    const td = document.createElement('td'); td.className = 'num'; td.textContent = v;
    tr.append(th, td);
    return tr;
  }));
}

/** "95 % CI 70–97 %" of a share interval. */
function shareCi([lo, hi]) {
  return `95 % CI ${Math.round(100 * lo)}–${Math.round(100 * hi)} %`;
}

/** A quantile over all runs, or "not reached" (too many runs left people aboard). */
function reached(s) {
  return s == null ? 'not reached' : fmtDuration(s);
}

const IMO_WORD = { pass: 'pass', fail: 'FAIL', not_assessed: 'not assessed' };

/** An answer shown while the form says something else is marked as such, never passed
 * off as the answer to the new inputs. */
function markStale(stale) {
  $('stale-note').hidden = !stale;
  $('answer-body').classList.toggle('stale', stale);
}

/** The form as a string, to tell an edit from an edit undone ('' when it cannot be read). */
function formSnapshot() {
  try { return JSON.stringify(scenarioFromForm()); } catch { return ''; }
}
let answeredForm = null;
let answeredId = null;
/** The form as it was submitted, until its answer is shown. */
let submittedForm = null;

function headline(rep) {
  const e = rep.summary?.evacuation_time_s;
  const h = $('headline');
  h.replaceChildren();
  if (!e) {
    h.textContent = 'No runs in this result.';
    return;
  }
  // Say first whether everybody got out: a run that left people aboard has no time.
  const runs = e.runs, out = e.runs - e.incomplete_runs;
  const word = (n) => `${n} run${n === 1 ? '' : 's'}`;
  if (e.incomplete_runs > 0) {
    const cut = e.time_limited_runs > 0 ? `, ${e.time_limited_runs} cut at > ${fmtDuration(e.time_limit_s)}` : '';
    h.append(`Everyone out in ${out} of ${word(runs)} (${shareCi(e.all_out_ci95)}${cut}); `
      + `p95 over all runs ${reached(e.p95)}`
      + (e.complete ? `; the ${word(out)} with everyone out took up to ${fmtDuration(e.complete.max)}` : ''));
  } else {
    h.append(`Everyone out in every run (${word(runs)}); 95 % of runs evacuated within ${fmtDuration(e.p95)}`
      + (runs > 1 ? ` (runs ${fmtDuration(e.complete.min)} to ${fmtDuration(e.complete.max)})` : ''));
  }
  if (rep.imo) {
    const s = document.createElement('span');
    s.className = rep.imo.verdict === 'not_assessed' ? 'na' : rep.imo.verdict;
    s.textContent = IMO_WORD[rep.imo.verdict] ?? rep.imo.verdict;
    const rest = rep.imo.text.replace(/^\S+( assessed)? /, ' ');
    h.append('; IMO assessment: ', s, rest);
  }
}

/** The IMO assessment with every term (MSC.1/Circ.1533: 1.25 (R + T) + 2/3 (E + L) ≤ n). */
function renderImo(imo) {
  const t = $('imo');
  if (!imo) {
    statsTable(t, [['Assessment', 'not made (no runs)']]);
    return;
  }
  const rt = imo.travel_s == null ? null : 1.25 * (imo.response_s + imo.travel_s);
  const el2 = (2 / 3) * imo.embarkation_launching_s;
  const estimate = imo.verdict === 'not_assessed' ? ' (estimate)' : '';
  const aboard = imo.runs_left_behind > 0
    ? `people left aboard in ${imo.runs_left_behind} run${imo.runs_left_behind === 1 ? '' : 's'}` : '';
  statsTable(t, [
    ['R: awareness (response) time', fmtDuration(imo.response_s)],
    ['T: travel time (p95 of all runs)', imo.travel_s == null ? 'not reached' : fmtDuration(imo.travel_s)],
    ['E + L: embarkation and launching', `${fmtDuration(imo.embarkation_launching_s)}${
      { given: ' (given, from trials)', 'muster list': ' (from the muster list\u2019s craft)', default: ' (the 30 min default)' }[imo.embarkation_launching_from] ?? ''}`],
    ['1.25 × (R + T)', rt == null ? '–' : fmtDuration(rt)],
    ['2/3 × (E + L)', fmtDuration(el2)],
    [`Total: 1.25 (R + T) + 2/3 (E + L)${estimate}`, imo.total_s == null ? '–' : fmtDuration(imo.total_s)],
    ['n: the limit', `${fmtDuration(imo.limit_s)} (${imo.main_vertical_zones} main vertical zones)`],
    ['Runs', `${imo.runs} (a verdict needs ${imo.min_runs})`],
    ['Verdict', imo.verdict === 'not_assessed' ? `not assessed: ${imo.runs} of ${imo.min_runs} runs${aboard ? `; ${aboard}` : ''}`
      : imo.verdict === 'pass' ? `pass: ${fmtDuration(imo.limit_s - imo.total_s)} to spare`
        : aboard ? `FAIL: ${aboard}`
          : `FAIL: ${fmtDuration(imo.total_s - imo.limit_s)} over`],
  ]);
  t.rows[t.rows.length - 1].classList.add(imo.verdict === 'not_assessed' ? 'na' : imo.verdict);
}

const RESPONSE = { day: 'day (awake, 300–500 s)', night: 'night (asleep, 420–700 s)', all_at_once: 'all at once (0 s)' };

function seaWords(sea) {
  if (!sea) return '–';
  if (sea.record) {
    const r = typeof sea.record === 'string' ? { id: sea.record } : sea.record;
    const name = r.name ?? motionRecords.find((m) => m.id === r.id)?.name ?? r.id ?? 'inline record';
    return `measured motion: ${name}${sea.extend ? ` (${sea.extend})` : ''}`;
  }
  if (sea.points != null) return `sea state ${sea.points} points`;
  if (sea.hs_m != null) return `Hs ${sea.hs_m} m, Tp ${sea.tp_s} s`;
  return '–';
}

function shipWords(ship) {
  if (!ship) return '–';
  if (typeof ship === 'object') return `${ship.name ?? 'inline ship'} (inline)`;
  const s = ships.find((x) => x.id === ship);
  return s ? `${s.name} (${ship})` : ship;
}

function populationWords(p) {
  if (!p) return '–';
  if (p.count != null) return `${p.count} people, ${RESPONSE[p.response] ?? (p.response ? 'own response times' : 'day')}`;
  if (p.groups) return p.groups.map((g) => `${g.count} ${g.name ?? 'people'}`).join(', ');
  return '–';
}

function repsWords(r) {
  if (r == null) return '–';
  if (typeof r === 'number') return `${r} run${r === 1 ? '' : 's'}`;
  if (r.auto) return `auto: until the ${r.auto.statistic ?? 'p95'} is known to ±${r.auto.half_width_s} s, at most ${r.auto.max}`;
  return JSON.stringify(r);
}

let serviceVersion = '';

/** The inputs of an answer, as asked (defaults filled in by the server). */
function renderInputs(sc, rep, id, job) {
  const h = sc.heading_deg;
  statsTable($('inputs'), [
    ['Ship', shipWords(sc.ship)],
    ['Sea', seaWords(sc.sea)],
    ['Speed', sc.speed_kn != null ? `${sc.speed_kn} kn` : '–'],
    ['Waves from', h != null ? `${h}° off the bow (${headingWords(h)})` : '–'],
    sc.damage ? ['Damage', `breach ${sc.damage.breach}; critical heel ${sc.damage.critical_heel_deg ?? 20}°; muster ${sc.damage.alarm_after_s ? `${fmtClock(sc.damage.alarm_after_s)} after the breach` : 'at the breach'}`]
    : sc.list?.heel_rate_deg_per_min != null
      ? ['List', `${sc.list.initial_heel_deg}° growing ${sc.list.heel_rate_deg_per_min}°/min to ${sc.list.final_heel_deg}°`]
      : sc.list?.points ? ['List', `${sc.list.points.length} points over ${sc.list.points.at(-1)[0]} s`]
        : ['Heel / trim', `${sc.heel_deg ?? 0}° / ${sc.trim_deg ?? 0}°`],
    ['People', populationWords(sc.population) + (rep.summary?.agents != null ? ` (${rep.summary.agents} placed)` : '')],
    ['Replications', typeof sc.replications === 'number' ? repsWords(sc.replications)
      : `${repsWords(sc.replications)}; ${rep.summary?.replications ?? '?'} run`],
    ['Seed', sc.seed != null ? String(sc.seed) : '–'],
    ['Scenario', `${sc.name ? `${sc.name} · ` : ''}${id}`],
    ['Submitted', job?.created_ms ? fmtStamp(job.created_ms, true) : '–'],
    ['Version', serviceVersion ? `shipevac ${serviceVersion}` : '–'],
  ]);
}

async function loadResult(id) {
  let rep;
  try {
    rep = await api(`/scenarios/${id}/result`);
  } catch (e) {
    $('answer-empty').hidden = false;
    $('answer-empty').textContent = `Could not load the result of ${id}: ${e.message}`;
    return;
  }
  const url = new URL(location.href);
  url.searchParams.set('scenario', id);
  history.replaceState(null, '', url);
  const [scen, bn, traj] = await Promise.all([
    api(`/scenarios/${id}`).catch(() => null),
    api(`/scenarios/${id}/bottlenecks`).catch(() => null),
    api(`/scenarios/${id}/trajectories?replication=0`).catch(() => null),
  ]);
  const sc = scen?.scenario ?? {};
  // A stored motion record is kept in the scenario by id; the report knows its name.
  const rec = rep.summary?.motion_record;
  if (sc.sea?.record?.id && !sc.sea.record.name && rec?.name) sc.sea = { ...sc.sea, record: { ...sc.sea.record, name: rec.name } };
  $('ask-again').hidden = !scen;
  $('ask-again').onclick = () => fillForm(sc, id);
  $('answer-empty').hidden = true;
  $('answer-body').hidden = false;
  // The form this answer is for: as submitted, or as it stands when an answer is
  // opened by its link; kept while the same answer is shown again.
  if (id !== answeredId) {
    answeredForm = submittedForm ?? formSnapshot();
    answeredId = id;
  }
  submittedForm = null;
  markStale(formSnapshot() !== answeredForm);
  headline(rep);
  const sea = sc.sea?.points != null ? `sea state ${sc.sea.points}` : sc.sea?.hs_m != null ? `Hs ${sc.sea.hs_m} m, Tp ${sc.sea.tp_s} s` : '';
  $('subline').textContent = [
    sc.ship, sea, sc.speed_kn != null ? `${sc.speed_kn} kn` : '', sc.heading_deg != null ? `waves ${sc.heading_deg}° off the bow` : '',
    `${rep.summary?.agents ?? '?'} people`, rep.summary?.replications === 1 ? '1 run' : `${rep.summary?.replications ?? '?'} runs`, `scenario ${id}`,
  ].filter(Boolean).join(' · ');

  const e = rep.summary?.evacuation_time_s;
  const kdeBox = $('plot-kde');
  kdeBox.replaceChildren();
  const p95Mark = e?.p95 != null ? [{ x: e.p95, label: `p95 ${fmtClock(e.p95)}` }] : [];
  const marksOnly = !rep.evacuation_time_kde?.x?.length;
  $('kde-caption').textContent = marksOnly
    ? 'Evacuation time of each run (a density needs 10 finished runs)'
    : `Evacuation time over runs (density of ${e?.complete?.n ?? ''} finished runs)`;
  $('plot-kde').setAttribute('aria-label', marksOnly ? 'The evacuation time of each run' : 'Density of the evacuation time');
  if (!marksOnly) {
    kdeBox.append(densityChart(rep.evacuation_time_kde, p95Mark));
  } else if (rep.summary?.runs?.length) {
    // Fewer than 10 finished runs: the runs themselves, not a made-up shape.
    const times = rep.summary.runs.map((r) => r.evacuation_time_s).filter((t) => t != null);
    kdeBox.append(runMarks(times, e?.incomplete_runs ?? 0, p95Mark));
  } else {
    kdeBox.textContent = 'No runs in this result.';
  }
  const list = rep.summary?.list;
  $('list-headline').hidden = !list;
  $('list-headline').textContent = list ? `As the list grows: ${list.headline}.` : '';
  $('share-list-caption').hidden = !list;
  const shareBox = $('plot-share');
  shareBox.replaceChildren();
  if (rep.evacuated_share?.mean?.length) {
    shareBox.append(shareChart(rep.evacuated_share, e?.p95 != null ? [{ x: e.p95, label: 'p95' }] : [], rep.summary?.list));
  } else {
    shareBox.textContent = 'No evacuated-share curve in this result.';
  }
  // Over all runs first (a run that left people aboard counts as never finishing),
  // then the runs with everyone out, and only those, said so.
  const c = e?.complete;
  const of = e?.incomplete_runs > 0 ? ' (runs with everyone out)' : '';
  statsTable($('stats'), [
    ['Runs with everyone out', e ? `${e.runs - e.incomplete_runs} of ${e.runs} (${shareCi(e.all_out_ci95)})` : '–'],
    ['Median, all runs', reached(e?.p50)], ['90th percentile, all runs', reached(e?.p90)],
    ['95th percentile, all runs', reached(e?.p95)],
    [`Fastest run${of}`, fmtDuration(c?.min)], [`Mean${of}`, fmtDuration(c?.mean)], [`Slowest run${of}`, fmtDuration(c?.max)],
    ['People evacuated (mean per run)', rep.summary?.evacuated?.toFixed(1) ?? '–'],
  ]);
  renderImo(rep.imo);
  renderDamage(rep.damage, rep.summary);
  renderInputs(sc, rep, id, scen?.job);
  $('print-answer').hidden = false;
  const f = rep.failures ?? { no_route: rep.summary?.failed ?? 0, time_limit: 0, total: rep.summary?.failed ?? 0 };
  const agents = rep.summary?.agents || 1;
  const fb = $('failures');
  fb.replaceChildren();
  fb.className = 'bars';
  const intro = document.createElement('p');
  intro.textContent = f.total > 0 ? `${f.total.toFixed(1)} people per run did not reach safety.` : 'Everyone reached safety in every run.';
  fb.append(intro);
  for (const [k, v] of [['No route', f.no_route], ['Lost footing, still holding on', f.no_footing ?? 0], ['Isolated by the list', f.isolated ?? 0], ['Trapped by water', f.trapped_by_water ?? 0], ['Time limit', f.time_limit], ['Total', f.total]]) {
    const row = document.createElement('div'); row.className = 'bar';
    const lab = document.createElement('span'); lab.textContent = k;
    const tr = document.createElement('span'); tr.className = 'track';
    const fill = document.createElement('span'); fill.className = 'fill'; fill.style.display = 'block';
    fill.style.width = `${Math.min(100, (100 * v) / agents)}%`;
    tr.append(fill);
    const n = document.createElement('span'); n.className = 'num'; n.textContent = v.toFixed(1);
    row.append(lab, tr, n); fb.append(row);
  }
  const mo = rep.motion ?? rep.summary?.motion;
  statsTable($('motion'), mo ? [
    ['Roll (rms / max)', `${mo.roll_deg.rms.toFixed(1)}° / ${mo.roll_deg.max.toFixed(1)}°`],
    ['Pitch (rms / max)', `${mo.pitch_deg.rms.toFixed(1)}° / ${mo.pitch_deg.max.toFixed(1)}°`],
    ['Heave (rms / max)', `${mo.heave_m.rms.toFixed(2)} m / ${mo.heave_m.max.toFixed(2)} m`],
    ['People who lost footing', rep.summary?.holding ? `${(100 * rep.summary.holding.share).toFixed(1)} %` : '–'],
    ['Motion-induced interruptions', rep.summary?.mii ? `${rep.summary.mii.per_min.toFixed(2)} per person-minute (worst deck ${rep.summary.mii.worst_deck}: ${rep.summary.mii.worst_deck_per_min.toFixed(2)}; criterion ${rep.summary.mii.criterion_per_min})` : '–'],
  ] : [['Ship motion', 'none (calm)']]);

  // Deck plan.
  let ship = null;
  try { ship = (await shipGeometry(sc.ship ?? 'builtin:costa-allegra')).ship; } catch { /* inline ship */ }
  if (!ship && sc.ship && typeof sc.ship === 'object') ship = sc.ship;
  renderDecks(ship, bn, traj, rep.damage, e?.p95);
  renderRanked(bn);
}

/** A damage case's answer: the headline, the ship's heel, trim and sinkage over time
 * against the evacuation, and when each deck takes water. */
function renderDamage(d, summary) {
  $('damage-card').hidden = !d;
  if (!d) return;
  $('damage-title').textContent = `Damage: breach ${d.breach}`;
  $('damage-headline').textContent = `${d.headline[0].toUpperCase()}${d.headline.slice(1)}.`;
  const p95 = summary?.evacuation_time_s?.p95;
  const tEnd = d.history.at(-1)?.t_s ?? 0;
  // Up to just past everyone out (and the critical heel); the whole flooding when
  // someone was left aboard.
  const tmax = p95 == null ? Math.max(60, tEnd) : Math.max(60, 1.15 * Math.max(p95, d.time_to_critical_heel_s ?? 0));
  const marks = [];
  if (p95 != null) marks.push({ x: p95, label: `everyone out (p95) ${fmtClock(p95)}` });
  if (d.time_to_critical_heel_s != null) marks.push({ x: d.time_to_critical_heel_s, label: `${d.critical_heel_deg}° at ${fmtClock(d.time_to_critical_heel_s)}` });
  $('plot-flood').replaceChildren(floodChart(d.history, tmax, marks));
  const outcome = { equilibrium: 'she settles (equilibrium)', still_flooding: 'still flooding at the time limit', capsized: 'she capsizes', sank: 'she sinks' }[d.outcome] ?? d.outcome;
  const last = d.history.at(-1);
  const a = d.aboard_at_critical_heel;
  // No "-0.0": a value that rounds to zero is zero.
  const fix = (v, k) => (Math.abs(v) < 0.5 * 10 ** -k ? 0 : v).toFixed(k);
  const rows = [
    ['Alarm', d.alarm_after_s > 0 ? `${fmtClock(d.alarm_after_s)} after the breach; the times here are since the alarm` : 'at the breach'],
    ['Outcome', `${outcome}${d.outcome_t_s != null ? ` at ${fmtClock(d.outcome_t_s)}` : ''}`],
    ['At the end', last ? `heel ${fix(last.heel_deg, 1)}°, trim ${fix(last.trim_deg, 2)}°, sinkage ${fix(last.sinkage_m, 2)} m (${d.outcome === 'equilibrium' ? 'settled by' : 'at'} ${fmtClock(last.t_s)})` : '–'],
    [`List reaches ${d.critical_heel_deg}°`, d.time_to_critical_heel_s != null ? fmtClock(d.time_to_critical_heel_s) : 'never (within the time limit)'],
    ['Aboard then', a ? `${a.mean.toFixed(1)} on average (95 % interval ${a.ci95?.[0] != null ? `${a.ci95[0].toFixed(1)}–${a.ci95[1].toFixed(1)}` : 'too few runs'}; at most ${a.max}; ${a.runs} runs)` : '–'],
    ['Damaged GM', d.damaged_gm_m != null ? `${d.damaged_gm_m.toFixed(2)} m (she rolls at it)` : '–'],
  ];
  for (const k of d.decks ?? []) {
    rows.push([`Deck ${k.deck}`, k.wet_s == null ? `stays dry (deepest ${(100 * k.max_depth_m).toFixed(0)} cm)`
      : `water from ${fmtClock(k.wet_s)}${k.closed_s != null ? `, closed (0.9 m) from ${fmtClock(k.closed_s)}` : ''}; deepest ${k.max_depth_m.toFixed(2)} m`]);
  }
  statsTable($('damage-table'), rows);
}

function renderRanked(bn, t = $('ranked'), select = $('deck-select')) {
  // One row per place: two clusters by the same stair read as one jam to the crew
  // (the list is worst first, so the first of each name is its worst).
  const seen = new Set();
  const rows = (bn?.ranked ?? []).filter((r) => {
    const k = `${r.deck}\u0000${r.place.replace(/ \(\d+ m away\)$/, '')}`;
    if (seen.has(k)) return false;
    seen.add(k);
    return true;
  }).slice(0, 8);
  if (!rows.length) {
    t.replaceChildren();
    const tr = document.createElement('tr'); const td = document.createElement('td');
    td.textContent = 'No crowding at or above level of service E anywhere.';
    tr.append(td); t.append(tr);
    return;
  }
  const head = document.createElement('tr');
  for (const h of ['Deck', 'Place', 'Peak (p/m²)', 'Congested', 'LoS', 'IMO congestion']) {
    const th = document.createElement('th'); th.scope = 'col'; th.textContent = h; head.append(th);
  }
  t.replaceChildren(head, ...rows.map((r) => {
    const tr = document.createElement('tr');
    for (const v of [r.deck, r.place, r.peak_density.toFixed(2), `${fmtDuration(r.congested_s)} (${(100 * r.congested_share).toFixed(0)} %)`, r.level_of_service, r.imo_congestion ? 'yes' : 'no']) {
      const td = document.createElement('td'); td.textContent = v; tr.append(td);
    }
    tr.tabIndex = 0;
    tr.title = 'Show this deck';
    const go = () => { select.value = r.deck; select.dispatchEvent(new Event('change')); };
    tr.addEventListener('click', go);
    tr.addEventListener('keydown', (ev) => { if (ev.key === 'Enter') go(); });
    return tr;
  }));
}

function renderDecks(ship, bn, traj, damage, p95) {
  const box = $('deck-plan');
  const sel = $('deck-select');
  stopReplay();
  if (!ship) {
    box.textContent = 'No ship geometry to draw.';
    return;
  }
  // One view per result; its gestures are bound to the container once.
  if (!deckView.view || deckView.view.container !== box) deckView.view = new DeckView(box);
  const view = deckView.view;
  view.onView = (z) => { $('zoom-level').textContent = `${z < 10 ? z.toFixed(1) : Math.round(z)}×`; };
  view.setShip(ship);
  view.setBottlenecks(bn);
  view.setWater(damage?.water);
  // Without a replay the water is drawn when everyone is out in 95 % of runs (or at the
  // end of the flooding computed).
  const water = damage?.water?.length > 0;
  const tStill = p95 ?? damage?.history?.at(-1)?.t_s ?? 0;
  $('water-note').hidden = !water;
  view.waterWhen = (t) => {
    if (!water) return;
    view.setWaterTime(t);
    $('water-when').textContent = `(as it stands at ${fmtClock(t)})`;
  };
  // Busiest deck first in the selector's default.
  let best = ship.decks[0]?.id, bestV = -1;
  for (const m of bn?.maps ?? []) {
    const v = m.peak_density.reduce((a, b) => a + b, 0);
    if (v > bestV) { bestV = v; best = m.deck; }
  }
  if (bn?.ranked?.length) best = bn.ranked[0].deck;
  sel.replaceChildren(...ship.decks.map((d) => {
    const o = document.createElement('option'); o.value = d.id; o.textContent = d.name; return o;
  }));
  sel.value = best;
  const redraw = () => {
    view.mode = $('heat-mode').value;
    view.layout = $('deck-layout').value;
    sel.disabled = view.layout === 'all';
    view.show(sel.value);
    legend($('heat-legend'), view.mode, view.scaleMax());
    drawFrame();
  };
  sel.onchange = () => { if ($('deck-layout').value === 'all') $('deck-layout').value = 'one'; redraw(); };
  $('heat-mode').onchange = redraw;
  $('deck-layout').onchange = redraw;
  $('zoom-in').onclick = () => view.zoomBy(1.5);
  $('zoom-out').onclick = () => view.zoomBy(1 / 1.5);
  $('zoom-reset').onclick = () => view.resetView();
  setupReplay(traj, ship);
  redraw();
  if (!traj?.frames?.length) view.waterWhen(tStill);
}

// ------------------------------------------------------------------ replay

const replay = { traj: null, split: null, i: 0, playing: false, raf: 0, last: 0, acc: 0 };

function stopReplay() {
  replay.playing = false;
  cancelAnimationFrame(replay.raf);
  $('play').textContent = '▶ Play';
  $('play').setAttribute('aria-label', 'Play');
}

function drawFrame() {
  const view = deckView.view;
  const t = replay.traj;
  if (!view || !t?.frames?.length || !replay.split) return;
  const k = Math.min(replay.i, t.frames.length - 1);
  const f = replay.split[k];
  const n = view.setFrame(f, t.decks);
  view.waterWhen?.(f.t);
  $('replay-time').textContent = fmtClock(f.t);
  $('scrub').value = String(replay.i);
  $('scrub').setAttribute('aria-valuetext', `${fmtClock(f.t)} after the alarm`);
  $('replay-count').textContent = view.layout === 'all'
    ? `${n.total - n.stairs} on the decks, ${n.stairs} on stairs`
    : `${n.deck} on this deck, ${n.stairs} on its stairs, ${n.total} still on their way`;
  $('replay-count').dataset.stairs = String(f.onStair.length);
}

function setupReplay(traj, ship) {
  replay.traj = traj;
  replay.split = traj?.frames?.length ? splitFrames(traj, ship) : null;
  replay.i = 0;
  const has = traj?.frames?.length > 0;
  $('replay').hidden = !has;
  $('replay-missing').hidden = has;
  $('replay-missing').textContent = 'No replay kept for this scenario (tick “Keep a replay” before submitting).';
  if (!has) return;
  $('scrub').max = String(traj.frames.length - 1);
}

function tick(now) {
  if (!replay.playing) return;
  const t = replay.traj;
  const dt = (now - replay.last) / 1000;
  replay.last = now;
  replay.acc += dt * Number($('replay-speed').value);
  const step = t.dt_s || 1;
  while (replay.acc >= step) { replay.acc -= step; replay.i++; }
  if (replay.i >= t.frames.length - 1) {
    replay.i = t.frames.length - 1;
    drawFrame();
    stopReplay();
    return;
  }
  drawFrame();
  replay.raf = requestAnimationFrame(tick);
}

function initReplay() {
  $('play').addEventListener('click', () => {
    if (!replay.traj) return;
    if (replay.playing) { stopReplay(); return; }
    if (replay.i >= replay.traj.frames.length - 1) replay.i = 0;
    replay.playing = true; replay.last = performance.now(); replay.acc = 0;
    $('play').textContent = '❚❚ Pause';
    $('play').setAttribute('aria-label', 'Pause');
    replay.raf = requestAnimationFrame(tick);
  });
  $('scrub').addEventListener('input', () => { replay.i = Number($('scrub').value); drawFrame(); });
}

// ------------------------------------------------------------------ compare

const ciText = (ci) => (ci && ci[0] != null && ci[1] != null
  ? `${Math.round(ci[0])}–${Math.round(ci[1])} s` : 'too few runs to bound');

/**
 * The crew's sentence for one sea state, the number first and at most 25 words (the
 * detail, with every interval, goes below it). A change of speed or heading is advised
 * only when the paired runs put the best option ahead of the present one beyond the
 * noise (verdict `better`); otherwise the sentence says the runs cannot tell them apart,
 * and to keep course and speed.
 */
function adviceText(adv, base) {
  const b = adv.best;
  const keep = 'keep course and speed';
  const lead = adv.best_p95_s == null
    ? `Everyone out in ${adv.best_replications - (adv.best_incomplete_runs ?? 0)} of ${adv.best_replications} runs at best`
    : `${fmtDuration(adv.best_p95_s)} p95`;
  const isBase = (o) => o.speed_kn === base.speed_kn && o.heading_deg === base.heading_deg;
  const parts = [];
  if (b.speed_kn < base.speed_kn) parts.push(`slow to ${b.speed_kn} kn`);
  else if (b.speed_kn > base.speed_kn) parts.push(`speed up to ${b.speed_kn} kn`);
  if (b.heading_deg !== base.heading_deg) parts.push(`put the waves ${b.heading_deg}° off the bow`);
  const change = parts.join(' and ');
  // Short words for the alarm: the sentence stays at most 25 words.
  const alarm = adv.best.alarm_after_s;
  const sea = `${adv.sea_points} points${alarm == null ? '' : alarm === 0 ? ', muster at once' : `, muster +${Math.round(alarm / 60)} min`}`;
  const pending = adv.resolved ? '' : ' (not resolved yet)';
  if (isBase(b) || !change) return `${lead}, ${sea}: ${keep}, the fastest option${pending}.`;
  // The present course's verdict against the best; absent when it is not in the grid.
  const here = (adv.comparisons ?? []).find(isBase);
  const verdict = here ? here.verdict : adv.significant ? 'better' : adv.resolved ? 'no_clear_difference' : 'not_resolved';
  const gain = adv.gain_over_current_s ?? here?.margin_s;
  if (verdict === 'better') {
    return `${lead}, ${sea}: ${change}${gain > 0 ? `, ${fmtDuration(gain)} faster than now` : ''}.`;
  }
  if (verdict === 'no_clear_difference') {
    return `${lead} at best, ${sea}: ${keep}; changing makes no clear difference.`;
  }
  return `${lead}, ${sea}: ${b.speed_kn} kn, waves ${b.heading_deg}° off the bow, may be faster (not resolved yet); ${keep}.`;
}

/** A sweep's question: its sea state and, on a damage sweep, its alarm after the breach. */
const questionKey = (p) => (p.alarm_after_s == null ? `${p.sea_points}` : `${p.sea_points}|${p.alarm_after_s}`);
const alarmWords = (a) => (a === 0 ? 'muster at the breach' : `muster ${a % 60 === 0 ? `${a / 60} min` : fmtDuration(a)} after the breach`);
const questionWords = (p) => `${p.sea_points} points${p.alarm_after_s != null ? `, ${alarmWords(p.alarm_after_s)}` : ''}`;
const adviceOf = (v, key) => v.advice.find((a) => questionKey({ sea_points: a.sea_points, alarm_after_s: a.best.alarm_after_s }) === key);

function renderSweep(v, base) {
  $('sweep-out').hidden = false;
  const keys = [...new Set(v.points.map(questionKey))];
  const speeds = [...new Set(v.points.map((p) => p.speed_kn))].sort((a, b) => a - b);
  const heads = [...new Set(v.points.map((p) => p.heading_deg))].sort((a, b) => a - b);
  const t = $('sweep-table');
  const cap = document.createElement('caption');
  cap.className = 'sr-only';
  cap.textContent = '95th-percentile evacuation time with its 95 % interval by sea state, speed (rows) and wave heading (columns)';
  const rows = [cap];
  for (const key of keys) {
    const adv = adviceOf(v, key);
    const here = v.points.filter((p) => questionKey(p) === key);
    const p95s = here.map((p) => p.p95_s).filter((x) => x != null);
    // Green → red over the spread of the p95s, but never over less than three times the
    // tolerance: options the advice counts as the same stay alike in colour, not 39 s
    // green beside 39 s red.
    const lo = Math.min(...p95s);
    const span = Math.max(Math.max(...p95s) - lo, 3 * (v.tolerance_s ?? 10));
    const head = document.createElement('tr');
    const alarm = here[0].alarm_after_s;
    const corner = document.createElement('th');
    corner.textContent = `${here[0].sea_points} pts${alarm != null ? `, ${alarmWords(alarm)}` : ''}: speed \\ waves`;
    head.append(corner);
    for (const h of heads) { const th = document.createElement('th'); th.scope = 'col'; th.textContent = `${h}°`; head.append(th); }
    rows.push(head);
    for (const s of speeds) {
      const tr = document.createElement('tr');
      const th = document.createElement('th'); th.scope = 'row'; th.textContent = `${s} kn`; tr.append(th);
      for (const h of heads) {
        const p = here.find((q) => q.speed_kn === s && q.heading_deg === h);
        const td = document.createElement('td');
        if (p?.p95_s != null) {
          td.textContent = fmtDuration(p.p95_s);
          const ci = document.createElement('span'); ci.className = 'small';
          ci.textContent = `CI ${ciText(p.p95_ci95)} · ${p.replications} runs`;
          td.append(ci);
          const g = span > 0 ? (p.p95_s - lo) / span : 0;
          td.classList.add('graded');
          td.style.setProperty('--cell-day', goodBad(g));
          td.style.setProperty('--cell-night', goodBad(g, true));
        } else {
          td.textContent = p ? `${p.status} ${Math.round(100 * p.progress)} %` : '–';
        }
        if (adv && adv.best.speed_kn === s && adv.best.heading_deg === h) {
          td.classList.add('best');
          const sm = document.createElement('span'); sm.className = 'small'; sm.textContent = 'best'; td.append(sm);
        }
        if (s === base.speed_kn && h === base.heading_deg) {
          td.classList.add('current');
          const sm = document.createElement('span'); sm.className = 'small'; sm.textContent = 'now'; td.append(sm);
        }
        tr.append(td);
      }
      rows.push(tr);
    }
  }
  t.replaceChildren(...rows);
  // One advice per sea state: the crew's sentence, then the core's paragraph with every
  // margin and its paired 95 % interval.
  const out = v.advice.map((adv) => {
    const div = document.createElement('div');
    const head = document.createElement('p'); head.textContent = adviceText(adv, base);
    const detail = document.createElement('p'); detail.className = 'small muted'; detail.textContent = adv.text;
    div.append(head, detail);
    return div;
  });
  if (out.length) $('advice').replaceChildren(...out);
  else $('advice').textContent = 'Waiting for the first sea state…';
  $('sweep-status').textContent = `${v.points_done} of ${v.points_total} points done`;
  sweepState.v = v; sweepState.base = base;
  const ps = $('polar-sea');
  const want = ps.value;
  const opts = keys.map((key) => {
    const o = document.createElement('option');
    o.value = key;
    o.textContent = questionWords(v.points.find((p) => questionKey(p) === key));
    return o;
  });
  if (ps.options.length !== opts.length || [...ps.options].some((o, i) => o.value !== opts[i].value)) {
    ps.replaceChildren(...opts);
    if (keys.includes(want)) ps.value = want;
  }
  renderPolar();
  $('print-sweep').hidden = false;
}

const sweepState = { v: null, base: null };

const VERDICT = {
  better: 'slower than the best beyond the noise',
  no_clear_difference: 'no clear difference',
  not_resolved: 'not resolved yet',
};

/** The polar diagram for the chosen sea state, with the paired advice in words. */
function renderPolar() {
  const { v, base } = sweepState;
  if (!v) return;
  const key = $('polar-sea').value;
  const here = v.points.filter((p) => questionKey(p) === key);
  if (!here.length) return;
  const speeds = [...new Set(here.map((p) => p.speed_kn))].sort((a, b) => a - b);
  const adv = adviceOf(v, key);
  const series = speeds.map((s) => ({ label: `${s} kn`, points: here.filter((p) => p.speed_kn === s) }));
  const bestSeries = adv ? speeds.indexOf(adv.best.speed_kn) : -1;
  $('polar').replaceChildren(polarChart(series, adv?.best ?? null, bestSeries, {
    minSpan: 3 * (adv?.tolerance_s ?? 10),
    current: base ? { series: speeds.indexOf(base.speed_kn), heading_deg: base.heading_deg } : null,
  }));
  const box = $('polar-advice');
  box.replaceChildren();
  const h = document.createElement('p');
  h.className = 'polar-head';
  if (!adv) {
    h.textContent = `${questionWords(here[0])}: waiting for these runs (${here.filter((p) => p.status === 'done').length} of ${here.length} options done).`;
    box.append(h);
    return;
  }
  h.textContent = adviceText(adv, base);
  const ul = document.createElement('ul');
  ul.className = 'margins';
  for (const c of adv.comparisons ?? []) {
    const li = document.createElement('li');
    const side = (x) => (x == null ? '…' : Math.round(x));
    const ci = c.margin_ci95 ? `${side(c.margin_ci95[0])} to ${side(c.margin_ci95[1])} s` : 'too few paired runs to bound';
    const aboard = c.incomplete_runs > 0 ? `, people left aboard in ${c.incomplete_runs} of ${c.replications} runs` : '';
    const margin = c.margin_s == null ? 'margin not reached' : `${c.margin_s >= 0 ? '+' : ''}${Math.round(c.margin_s)} s against the best`;
    li.textContent = `${c.speed_kn} kn, waves ${c.heading_deg}° off the bow: p95 ${reached(c.p95_s)}${aboard}, ` +
      `${margin} (paired 95 % CI ${ci}, ${c.paired_runs} paired runs): ${VERDICT[c.verdict] ?? c.verdict}`;
    li.dataset.verdict = c.verdict;
    ul.append(li);
  }
  const para = document.createElement('p');
  para.className = 'small muted';
  para.textContent = adv.text;
  box.append(h, ul, para);
}

/** Follow a sweep until every point is final; `base` is its base scenario. */
function followSweep(id, base) {
  clearInterval(sweepState.timer);
  const url = new URL(location.href);
  url.searchParams.set('sweep', id);
  history.replaceState(null, '', url);
  const poll = async () => {
    try {
      const v = await api(`/sweeps/${id}`);
      renderSweep(v, base);
      sweepInputs(v, base, id);
      if (v.status === 'done') {
        clearInterval(sweepState.timer);
        $('sweep-submit').disabled = false;
        loadHistory(true);
      }
    } catch (e) { $('sweep-status').textContent = e.message; }
  };
  sweepState.timer = setInterval(poll, 1500);
  poll();
}

function sweepInputs(v, base, id) {
  const list = (k) => [...new Set(v.points.map((p) => p[k]))];
  $('sweep-subline').textContent = [v.name || null, `sweep ${id}`, shipWords(base.ship), populationWords(base.population),
    `${repsWords(base.replications)} per option`, `seed ${base.seed ?? '–'}`].filter(Boolean).join(' · ');
  statsTable($('sweep-inputs'), [
    ['Sweep', `${v.name ? `${v.name} · ` : ''}${id}`],
    ['Ship', shipWords(base.ship)],
    ['Sea states', list('sea_points').map((x) => `${x} points`).join(', ')],
    ['Speeds', list('speed_kn').map((x) => `${x} kn`).join(', ')],
    ['Wave headings', list('heading_deg').map((x) => `${x}°`).join(', ')],
    ...(v.points.some((p) => p.alarm_after_s != null)
      ? [['Muster after the breach', list('alarm_after_s').map((x) => `${x / 60} min`).join(', ')]] : []),
    ['Now (base scenario)', `${base.speed_kn} kn, waves ${base.heading_deg}° off the bow`],
    ['People', populationWords(base.population)],
    ['Replications per option', repsWords(base.replications)],
    ['Same within (tolerance)', `${v.tolerance_s} s`],
    ['Seed', base.seed != null ? String(base.seed) : '–'],
    ['Version', serviceVersion ? `shipevac ${serviceVersion}` : '–'],
  ]);
}

/** Open a stored sweep (a `?sweep=ID` link): its base scenario is in its jobs. */
async function openSweep(id) {
  try {
    const v = await api(`/sweeps/${id}`);
    const job = v.points[0]?.job_id;
    const sc = job ? await api(`/scenarios/${job}`) : null;
    const base = sc?.scenario?.sweep_question?.scenario ?? {};
    const list = (k) => [...new Set(v.points.map((p) => p[k]))].join(', ');
    $('s-points').value = list('sea_points');
    $('s-speeds').value = list('speed_kn');
    $('s-headings').value = list('heading_deg');
    $('s-alarms').value = v.points.some((p) => p.alarm_after_s != null)
      ? [...new Set(v.points.map((p) => p.alarm_after_s / 60))].join(', ') : '';
    $('s-tol').value = String(v.tolerance_s);
    if (typeof base.replications === 'number') $('s-reps').value = String(base.replications);
    else if (base.replications?.auto) $('s-reps').value = 'auto';
    if (v.status !== 'done') $('sweep-submit').disabled = true;
    followSweep(id, base);
  } catch (e) {
    $('sweep-status').textContent = `Could not open sweep ${id}: ${e.message}`;
  }
}

// "10" → 10; "auto" → run until the p95's 95 % interval is ±5 s (at most 200 runs, so
// a dashboard sweep stays minutes, not hours).
function replicationsFrom(text) {
  const t = text.trim();
  if (t === 'auto') return { auto: { statistic: 'p95', half_width_s: 5, max: 200 } };
  return t === '' ? null : Number(t);
}

function initCompare() {
  const form = $('sweep-form');
  $('polar-sea').addEventListener('change', renderPolar);
  form.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    clearErrors(form);
    clearInterval(sweepState.timer);
    const base = scenarioFromForm();
    delete base.trajectories;
    // The sweep sets the sea of every point itself: no need to send a record along.
    if (base.sea?.record) base.sea = { points: 0 };
    base.replications = replicationsFrom($('s-reps').value);
    const req = {
      scenario: base,
      sea_points: list($('s-points').value),
      speeds_kn: list($('s-speeds').value),
      headings_deg: list($('s-headings').value),
    };
    const tol = num($('s-tol'));
    if (tol != null) req.advice = { tolerance_s: tol };
    const alarms = list($('s-alarms').value);
    if (alarms.length) req.alarms_after_s = alarms.map((m) => (Number.isFinite(m) ? m * 60 : m));
    $('sweep-submit').disabled = true;
    try {
      const r = await api('/sweeps', { method: 'POST', body: JSON.stringify(req) });
      $('sweep-status').textContent = `Sweep ${r.id}: ${r.points} points queued`;
      followSweep(r.id, base);
      loadHistory(true);
    } catch (e) {
      $('sweep-submit').disabled = false;
      showError(form, 'e2-', e);
    }
  });
}

// ------------------------------------------------------------------ assess

const assessState = { timer: 0 };
const mmss = (s) => (s == null ? '–' : fmtClock(s));

/** The assessment's request from its form, on the ship of the Ask form. */
function assessRequest() {
  const req = { ship: $('f-ship').value };
  const put = (k, v) => { if (v != null) req[k] = v; };
  put('runs', num($('a-runs')));
  put('seed', num($('a-seed')));
  put('heel_deg', num($('a-heel')));
  put('trim_deg', num($('a-trim')));
  const el2 = num($('a-el'));
  if (el2 != null) req.embarkation_launching_s = el2 * 60;
  return req;
}

/** The case with the longest total (one not reached counts as the longest): the one that decides. */
const worstCase = (cases) => cases.reduce((a, c) => ((c.total_s ?? Infinity) > (a.total_s ?? Infinity) ? c : a), cases[0]);

function renderAssessment(v) {
  const r = v.report;
  $('assess-status').textContent = v.status === 'done' ? `Assessment ${v.id}: done`
    : v.status === 'failed' ? `Assessment ${v.id} failed: ${v.error ?? 'no message'}`
      : `Assessment ${v.id}: ${v.status}, ${v.runs_done} of ${v.runs_total} runs`;
  if (!r) return;
  $('assess-out').hidden = false;
  $('print-assess').hidden = false;
  const h = $('assess-verdict');
  const word = document.createElement('span');
  word.className = r.verdict === 'not_assessed' ? 'na' : r.verdict;
  word.textContent = IMO_WORD[r.verdict] ?? r.verdict;
  const worst = worstCase(r.cases);
  h.replaceChildren('IMO assessment: ', word, ` · ${r.request.runs} runs a case · worst case ${worst.name}: `
    + `${worst.total_s == null ? 'not reached' : mmss(worst.total_s)} of ${mmss(worst.limit_s)}`);
  const t = $('assess-table');
  const head = ['Case', 'Runs', 'R', 'T', 'E', 'L', '1.25 (R + T) + 2/3 (E + L)', 'n', 'Verdict'];
  const thead = document.createElement('thead');
  const hr = document.createElement('tr');
  for (const x of head) { const th = document.createElement('th'); th.scope = 'col'; th.textContent = x; hr.append(th); }
  thead.append(hr);
  const tbody = document.createElement('tbody');
  for (const c of r.cases) {
    const tr = document.createElement('tr');
    tr.dataset.case = c.case;
    const cells = [c.name, String(c.runs), mmss(c.r_s), mmss(c.t_s), mmss(c.e_s), mmss(c.l_s),
      c.total_s == null ? 'not reached' : mmss(c.total_s), mmss(c.limit_s), c.text];
    cells.forEach((x, i) => {
      const td = document.createElement(i === 0 ? 'th' : 'td');
      if (i === 0) td.scope = 'row';
      td.textContent = x;
      if (i === 8) td.className = c.verdict === 'not_assessed' ? 'na' : c.verdict;
      tr.append(td);
    });
    tbody.append(tr);
  }
  t.replaceChildren(thead, tbody);
  const notes = [];
  notes.push(r.embarkation_launching_from === 'muster list'
    ? `E + L from the muster list's survival craft at ${r.request.heel_deg}° list and ${r.request.trim_deg}° trim`
      + (r.abandonment?.lost_craft?.length ? ` (lost past the appliances' limits: ${r.abandonment.lost_craft.join(', ')})` : '')
    : `E + L given from trials: ${mmss(r.cases[0]?.embarkation_launching_s)}`);
  for (const c of r.cases) {
    if (c.unavailable?.length) notes.push(`${c.name}: without ${c.unavailable.length} stair flights (${c.unavailable.join(', ')})`);
    if (c.runs_left_behind) notes.push(`${c.name}: people left aboard in ${c.runs_left_behind} runs`);
    if (c.reassigned > 0) notes.push(`${c.name}: ${c.reassigned.toFixed(1)} people a run sent to another station than their own`);
  }
  $('assess-notes').textContent = `${notes.join('. ')}. Times m:s; R is the response time of the last person to arrive in the counted run (the ⌈0.95 N⌉-th shortest), T their travel after it.`;
  $('assess-curves').replaceChildren(...r.cases.map((c) => {
    const card = document.createElement('div');
    card.className = 'card';
    const h3 = document.createElement('h3');
    h3.textContent = `${c.name}: arrivals in the counted run (run ${c.counted_run})`;
    const stations = c.stations.filter((s) => s.kind === 'assembly');
    const crew = c.stations.filter((s) => s.kind === 'duty').flatMap((s) => s.counted_run_s).sort((a, b) => a - b);
    const curves = stations.map((s, k) => ({ label: `station ${s.id} (deck ${s.deck})`, times: s.counted_run_s, cls: `s${k % 6}` }));
    if (crew.length) curves.push({ label: 'crew at their duty stations', times: crew, cls: 'crew' });
    const plot = document.createElement('div');
    plot.className = 'plot';
    plot.setAttribute('role', 'img');
    plot.setAttribute('aria-label', `People arrived at each assembly station against time, ${c.name} case`);
    plot.append(arrivalChart(curves, c.assembly_s != null ? [{ x: c.assembly_s, label: `R + T ${mmss(c.assembly_s)}` }] : []));
    const key = document.createElement('ul');
    key.className = 'arrival-key';
    for (const cv of curves) {
      const li = document.createElement('li');
      li.append(el('svg', { viewBox: '0 0 24 8', class: 'arrivals' }, el('line', { class: `aline ${cv.cls}`, x1: 0, x2: 24, y1: 4, y2: 4 })),
        `${cv.label}: ${cv.times.length}`);
      key.append(li);
    }
    card.append(h3, plot, key);
    return card;
  }));
  statsTable($('assess-inputs'), [
    ['Assessment', `${v.name} · ${v.id}`],
    ['Ship', shipWords(v.ship)],
    ['Runs per case', String(r.request.runs)],
    ['Seed', String(r.request.seed)],
    ['List and trim for E + L', `${r.request.heel_deg}°, ${r.request.trim_deg}°`],
    ['E + L from', r.embarkation_launching_from],
    ['Version', `shipevac ${r.version}`],
  ]);
  renderAssessCongestion(v);
}

/** The chosen case's mean density maps on the deck plan, and its worst places. */
async function renderAssessCongestion(v) {
  const cases = v.report.cases;
  const caseSel = $('assess-case');
  const keep = caseSel.value;
  caseSel.replaceChildren(...cases.map((c) => {
    const o = document.createElement('option'); o.value = c.case; o.textContent = c.name; return o;
  }));
  // The worst case first: where the assessment is decided.
  const worst = worstCase(cases);
  caseSel.value = cases.some((c) => c.case === keep) ? keep : worst.case;
  let ship = null;
  try {
    ship = (await shipGeometry(v.ship)).ship ?? null;
  } catch { /* an inline ship: no geometry served */ }
  if (!ship) $('assess-plan').textContent = `No deck plan to draw for ${v.ship}.`;
  if (!assessState.view) assessState.view = new DeckView($('assess-plan'));
  const view = assessState.view;
  const deckSel = $('assess-deck');
  const draw = (pickDeck) => {
    const c = cases.find((x) => x.case === caseSel.value) ?? cases[0];
    $('assess-congestion-h').textContent = `Congestion, ${c.name} case: mean over ${c.runs} runs`;
    renderRanked(c.bottlenecks, $('assess-ranked'), deckSel);
    if (!ship) return;
    view.setShip(ship);
    view.setBottlenecks(c.bottlenecks);
    if (pickDeck) {
      deckSel.replaceChildren(...ship.decks.map((d) => {
        const o = document.createElement('option'); o.value = d.id; o.textContent = d.name; return o;
      }));
      deckSel.value = c.bottlenecks?.ranked?.[0]?.deck ?? ship.decks[0]?.id;
    }
    view.mode = $('assess-heat').value;
    view.show(deckSel.value);
    legend($('assess-legend'), view.mode, view.scaleMax());
  };
  caseSel.onchange = () => draw(true);
  deckSel.onchange = () => draw(false);
  $('assess-heat').onchange = () => draw(false);
  draw(true);
}

function followAssessment(id) {
  clearInterval(assessState.timer);
  const url = new URL(location.href);
  url.searchParams.set('assessment', id);
  history.replaceState(null, '', url);
  const poll = async () => {
    try {
      const v = await api(`/assessments/${id}`);
      renderAssessment(v);
      if (['done', 'failed', 'cancelled'].includes(v.status)) {
        clearInterval(assessState.timer);
        $('assess-submit').disabled = false;
        loadHistory(true);
      }
    } catch (e) { $('assess-status').textContent = e.message; }
  };
  assessState.timer = setInterval(poll, 1500);
  return poll();
}

/** Open a stored assessment (a `?assessment=ID` link), its inputs back in the form. */
async function openAssessment(id) {
  try {
    const v = await api(`/assessments/${id}`);
    const q = v.request;
    $('a-runs').value = String(q.runs);
    $('a-seed').value = String(q.seed);
    $('a-heel').value = String(q.heel_deg);
    $('a-trim').value = String(q.trim_deg);
    $('a-el').value = q.embarkation_launching_s != null ? String(q.embarkation_launching_s / 60) : '';
    if (!['done', 'failed', 'cancelled'].includes(v.status)) $('assess-submit').disabled = true;
    await followAssessment(id);
  } catch (e) {
    $('assess-status').textContent = `Could not open assessment ${id}: ${e.message}`;
  }
}

function initAssess() {
  const form = $('assess-form');
  form.addEventListener('submit', async (ev) => {
    ev.preventDefault();
    clearErrors(form);
    $('assess-submit').disabled = true;
    try {
      const r = await api('/assessments', { method: 'POST', body: JSON.stringify(assessRequest()) });
      $('assess-out').hidden = true;
      followAssessment(r.id);
      loadHistory(true);
    } catch (e) {
      $('assess-submit').disabled = false;
      showError(form, 'e3-', e);
    }
  });
}

// ------------------------------------------------------------------ history

const historyState = { next: null, loading: false, seq: 0 };

/** "2026-12-24 13:22 UTC+01:00": 24-hour local time with its offset, the same on any
 * browser (a 12-hour date without a zone reads wrongly across a ship's time zones). */
function fmtStamp(ms, seconds = false) {
  const d = new Date(ms);
  const p = (n) => String(n).padStart(2, '0');
  const off = -d.getTimezoneOffset();
  const zone = off === 0 ? 'UTC' : `UTC${off > 0 ? '+' : '−'}${p(Math.floor(Math.abs(off) / 60))}:${p(Math.abs(off) % 60)}`;
  const time = `${p(d.getHours())}:${p(d.getMinutes())}${seconds ? `:${p(d.getSeconds())}` : ''}`;
  return `${d.getFullYear()}-${p(d.getMonth() + 1)}-${p(d.getDate())} ${time} ${zone}`;
}

function when(ms) {
  if (!ms) return ['–', ''];
  const ago = (Date.now() - ms) / 1000;
  const rel = ago < 90 ? 'just now' : ago < 5400 ? `${Math.round(ago / 60)} min ago` : ago < 129600 ? `${Math.round(ago / 3600)} h ago` : `${Math.round(ago / 86400)} days ago`;
  return [fmtStamp(ms), rel];
}

const span = (xs, unit) => {
  if (!Array.isArray(xs) || !xs.length) return '–';
  return xs.length === 1 ? `${xs[0]}${unit}` : `${xs.join(', ')}${unit}`;
};

function historyRow(e) {
  const tr = document.createElement('tr');
  tr.dataset.kind = e.kind;
  tr.dataset.id = e.id;
  const name = document.createElement('td');
  const a = document.createElement('a');
  a.href = e.links?.page ?? (e.kind === 'sweep' ? `/?sweep=${e.id}` : `/?scenario=${e.id}`);
  a.textContent = e.name || e.kind;
  a.title = `Open ${e.kind} ${e.id}`;
  name.append(a);
  if (e.kind !== 'scenario') {
    const k = document.createElement('span'); k.className = 'kind'; k.textContent = e.kind; name.append(' ', k);
  }
  const id = document.createElement('span'); id.className = 'small muted'; id.textContent = e.id; name.append(id);
  const known = ships.find((x) => x.id === e.ship);
  const ship = e.ship ? (known?.name ?? e.ship) : `${e.ship_name ?? 'inline ship'} (inline)`;
  const sea = e.kind === 'sweep' ? `${span(e.sea_points, '')} points` : e.kind === 'assessment' ? 'IMO cases' : seaWords(e.sea);
  const speed = e.kind === 'sweep' ? span(e.speeds_kn, ' kn') : e.speed_kn != null ? `${e.speed_kn} kn` : '–';
  const head = e.kind === 'sweep' ? span(e.headings_deg, '°') : e.heading_deg != null ? `${e.heading_deg}°` : '–';
  const status = document.createElement('td');
  const b = document.createElement('span'); b.className = `badge ${e.status}`; b.textContent = e.status;
  status.append(b);
  if (e.kind === 'sweep' && e.status !== 'done') status.append(` ${e.jobs_final} of ${e.jobs} sea states`);
  else if (e.status === 'running') status.append(` ${Math.round(100 * e.progress)} %`);
  const p95 = document.createElement('td'); p95.className = 'num';
  p95.textContent = e.p95_s != null ? `${e.kind === 'sweep' ? 'best ' : ''}${fmtDuration(e.p95_s)}` : '–';
  const cells = [ship, sea, speed, head].map((t) => { const td = document.createElement('td'); td.textContent = t; return td; });
  if (e.ship) cells[0].title = e.ship;
  const w = document.createElement('td');
  const [abs, rel] = when(e.created_ms);
  w.append(abs);
  if (rel) { const r = document.createElement('span'); r.className = 'small muted'; r.textContent = rel; w.append(r); }
  tr.append(name, ...cells, status, p95, w);
  return tr;
}

/** Load the first page (reset) or the next one. */
async function loadHistory(reset) {
  const seq = ++historyState.seq;
  const params = new URLSearchParams({ limit: '20' });
  if ($('h-ship').value) params.set('ship', $('h-ship').value);
  if ($('h-status').value) params.set('status', $('h-status').value);
  if (!reset && historyState.next) params.set('before', historyState.next);
  $('history-error').textContent = '';
  try {
    const page = await api(`/scenarios?${params}`);
    if (seq !== historyState.seq) return; // a newer load started meanwhile
    const body = $('history-body');
    if (reset) body.replaceChildren();
    body.append(...page.items.map(historyRow));
    historyState.next = page.next;
    $('history-more').hidden = !page.next;
    $('history-empty').hidden = body.rows.length > 0;
    $('history').dataset.loaded = String(body.rows.length);
  } catch (e) {
    $('history-error').textContent = `Could not load the history: ${e.message}`;
  }
}

function initHistory() {
  $('history-refresh').addEventListener('click', () => loadHistory(true));
  $('h-ship').addEventListener('change', () => loadHistory(true));
  $('h-status').addEventListener('change', () => loadHistory(true));
  $('history-more').addEventListener('click', () => loadHistory(false));
  $('history-form').addEventListener('submit', (ev) => { ev.preventDefault(); loadHistory(true); });
}

function historyShips() {
  const sel = $('h-ship');
  const keep = sel.value;
  const all = document.createElement('option'); all.value = ''; all.textContent = 'All ships';
  sel.replaceChildren(all, ...ships.map((s) => {
    const o = document.createElement('option'); o.value = s.id; o.textContent = s.name; return o;
  }));
  sel.value = keep;
}

// ------------------------------------------------------------------ print

/** Print one report: the answer or the sweep (A4, no controls; see style.css). */
function printReport(what) {
  document.body.dataset.print = what;
  $('report-meta').textContent = `Printed ${fmtStamp(Date.now())} · shipevac ${serviceVersion || ''} ·`;
  window.print();
}

function initPrint() {
  $('print-answer').addEventListener('click', () => printReport('answer'));
  $('print-sweep').addEventListener('click', () => printReport('sweep'));
  $('print-assess').addEventListener('click', () => printReport('assess'));
  window.addEventListener('afterprint', () => { delete document.body.dataset.print; });
}

// ------------------------------------------------------------------ start

async function main() {
  initTheme();
  initCompass();
  initAsk();
  initReplay();
  initCompare();
  initAssess();
  initHistory();
  initPrint();
  api('/health').then((h) => { serviceVersion = h?.version ?? ''; $('report-meta').textContent = `shipevac ${serviceVersion} ·`; }).catch(() => {});
  await Promise.all([loadShips(), loadRecords()]);
  refreshBreaches();
  historyShips();
  loadHistory(true);
  const q = new URLSearchParams(location.search);
  const id = q.get('scenario');
  const waits = [];
  if (id) {
    try {
      const j = await api(`/jobs/${id}`);
      if (j.status === 'done') waits.push(loadResult(id));
      else { showJob(id, j.status, j.progress); followJob(id); }
    } catch (e) {
      $('answer-empty').textContent = `No scenario ${id} here (${e.message}).`;
    }
  }
  const sw = q.get('sweep');
  if (sw) waits.push(openSweep(sw));
  const as = q.get('assessment');
  if (as) waits.push(openAssessment(as));
  await Promise.all(waits);
  document.body.dataset.ready = 'true';
}

main();
