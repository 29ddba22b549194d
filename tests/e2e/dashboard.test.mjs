// Real-browser tests of the dashboard: Playwright (playwright-core) driving Debian's
// chromium headless against a running `shipevac serve` (BASE_URL, set by run.sh).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { chromium } from 'playwright-core';

const BASE = process.env.BASE_URL ?? 'http://127.0.0.1:8080';
const SHOTS = process.env.SHOT_DIR ?? path.resolve('target/e2e');
const CHROMIUM = process.env.CHROMIUM ?? '/usr/bin/chromium';
fs.mkdirSync(SHOTS, { recursive: true });

let ctx;
let profile;
/** Ids made by earlier tests for later ones (tests run in order, one at a time). */
let sweepId = null;
let stairScenario = null;
const pageErrors = [];

before(async () => {
  profile = fs.mkdtempSync(path.join(os.tmpdir(), 'shipevac-e2e-profile-'));
  ctx = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync'],
    viewport: { width: 1366, height: 900 },
  });
});

after(async () => {
  await ctx?.close();
  fs.rmSync(profile, { recursive: true, force: true });
});

async function open(viewport) {
  const page = await ctx.newPage();
  if (viewport) await page.setViewportSize(viewport);
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  // Console errors, except the browser's own line for the 422s the tests provoke.
  page.on('console', (m) => {
    if (m.type() === 'error' && !/status of 422/.test(m.text())) pageErrors.push(m.text());
  });
  await page.goto(BASE + '/');
  await page.waitForSelector('body[data-ready="true"]', { timeout: 15000 });
  return page;
}

/** Fill the form with a small, fast scenario. */
async function smallScenario(page) {
  await page.selectOption('#f-points', '5');
  await page.fill('#f-speed', '15');
  await page.fill('#f-heading', '30');
  await page.fill('#f-count', '20');
  await page.selectOption('#f-response', 'all_at_once');
  await page.fill('#f-reps', '2');
}

/** Wait until `fn(arg)` holds in the page: every assertion waits for the state it checks
 * (a loaded machine draws late), and fails with `what` if it never comes. */
async function until(page, what, fn, arg, timeout = 30000) {
  try {
    await page.waitForFunction(fn, arg, { timeout });
  } catch (e) {
    assert.fail(`timed out waiting for ${what}: ${e.message.split('\n')[0]}`);
  }
}

const shot = (page, name, fullPage = true) => page.screenshot({ path: path.join(SHOTS, `${name}.png`), fullPage });

test('page loads: ships listed, every input labelled, no script errors', async () => {
  const page = await open();
  await until(page, 'the built-in ship in the list',
    () => [...document.querySelectorAll('#f-ship option')].some((o) => o.value === 'builtin:costa-allegra'));
  const ships = await page.$$eval('#f-ship option', (o) => o.map((x) => x.value));
  assert.ok(ships.includes('builtin:costa-allegra'), `ships: ${ships}`);
  const unlabelled = await page.$$eval('input, select', (els) => els
    .filter((e) => e.type !== 'hidden' && e.type !== 'radio')
    .filter((e) => !(e.labels?.length) && !e.getAttribute('aria-label') && !e.closest('label'))
    .map((e) => e.id || e.name));
  assert.deepEqual(unlabelled, []);
  await shot(page, '01-ask');
  assert.deepEqual(pageErrors, []);
  await page.close();
});

test('compass: keyboard and number input agree', async () => {
  const page = await open();
  await page.fill('#f-heading', '0');
  await page.dispatchEvent('#f-heading', 'input');
  await page.focus('#compass');
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('ArrowRight');
  await until(page, 'heading 10', () => document.querySelector('#f-heading').value === '10');
  assert.equal(await page.inputValue('#f-heading'), '10');
  for (let i = 0; i < 16; i++) await page.keyboard.press('ArrowRight');
  await until(page, 'heading 90 in words', () => document.querySelector('#f-heading').value === '90'
    && /beam seas from starboard/.test(document.querySelector('#heading-words').textContent)
    && document.querySelector('#compass').getAttribute('aria-valuenow') === '90');
  assert.equal(await page.inputValue('#f-heading'), '90');
  assert.match(await page.textContent('#heading-words'), /beam seas from starboard/);
  assert.equal(await page.getAttribute('#compass', 'aria-valuenow'), '90');
  await page.close();
});

test('submit a small scenario: live progress, headline, density plot, deck heat map, replay', async () => {
  const page = await open();
  await smallScenario(page);
  await page.click('#submit');
  await page.waitForSelector('#job:not([hidden])');
  await page.waitForFunction(() => /95 % of runs evacuated within/.test(document.querySelector('#headline')?.textContent ?? ''),
    null, { timeout: 90000 });
  // Two runs: the headline names them, and the IMO block gives no verdict from fewer
  // than 50 (Circ.1533), only its arithmetic as an estimate.
  await until(page, 'the IMO line and status done',
    () => /IMO assessment: not assessed \(2 of 50 runs; estimate \d+ min of \d+\)/.test(document.querySelector('#headline').textContent)
      && document.querySelector('#job-status')?.textContent === 'done');
  const head = await page.textContent('#headline');
  assert.match(head, /Everyone out in every run \(2 runs\)/);
  assert.match(head, /IMO assessment: not assessed \(2 of 50 runs; estimate \d+ min of \d+\)/);
  assert.equal(await page.textContent('#job-status'), 'done');

  // Two runs draw no density (it would invent a shape): each run is a mark instead.
  await until(page, 'the run marks and share plot',
    () => document.querySelectorAll('#plot-kde svg line.run-mark').length === 2
      && (document.querySelector('#plot-share svg path.band')?.getAttribute('d')?.length ?? 0) > 100);
  assert.equal(await page.$$eval('#plot-kde svg path.line', (p) => p.length), 0);

  // Edit an input after the answer: the answer says it is not for the new inputs.
  assert.equal(await page.isVisible('#stale-note'), false);
  await page.fill('#f-speed', '10');
  await until(page, 'the stale note', () => !document.querySelector('#stale-note').hidden);
  // Undone, the answer is theirs again.
  await page.fill('#f-speed', '15');
  await until(page, 'the stale note gone', () => document.querySelector('#stale-note').hidden);
  const shareLen = await page.$eval('#plot-share svg path.band', (p) => p.getAttribute('d').length);
  assert.ok(shareLen > 100);

  // Deck plan: geometry and heat cells drawn on the selected deck (drawn after the
  // headline, once the ship and the bottleneck maps have loaded).
  await until(page, 'the deck plan with walkable areas, heat cells and 8 decks', () => {
    const svg = document.querySelector('#deck-plan svg');
    const b = svg?.getBoundingClientRect();
    return svg && svg.querySelectorAll('path.walk').length > 0
      && svg.querySelectorAll('g.heat rect').length > 0
      && document.querySelectorAll('#deck-select option').length === 8
      && b.width > 300 && b.height > 40;
  });
  const walk = await page.$$eval('#deck-plan svg path.walk', (p) => p.length);
  assert.ok(walk > 0, 'walkable areas drawn');
  const cells = await page.$$eval('#deck-plan svg g.heat rect', (r) => r.length);
  assert.ok(cells > 0, `heat cells drawn: ${cells}`);
  const decks = await page.$$eval('#deck-select option', (o) => o.length);
  assert.equal(decks, 8);
  const box = await page.$eval('#deck-plan svg', (s) => { const b = s.getBoundingClientRect(); return [b.width, b.height]; });
  assert.ok(box[0] > 300 && box[1] > 40, `deck plan size ${box}`);
  await shot(page, '02-answer');

  // Replay: scrub to a frame with people, then play and pause.
  await until(page, 'the replay controls', () => {
    const r = document.querySelector('#replay');
    return r && !r.hidden && r.getBoundingClientRect().height > 0;
  });
  assert.equal(await page.isVisible('#replay'), true);
  await page.$eval('#scrub', (s) => { s.value = '5'; s.dispatchEvent(new Event('input')); });
  await page.selectOption('#deck-select', { index: 4 });
  const counts = [];
  for (let d = 0; d < 8; d++) {
    await page.selectOption('#deck-select', { index: d });
    await until(page, `deck ${d} drawn with its agents layer`, (i) => {
      const sel = document.querySelector('#deck-select');
      return sel.selectedIndex === i && document.querySelector('#deck-plan svg g.agents') !== null;
    }, d);
    counts.push(await page.$$eval('#deck-plan svg g.agents circle:not([display])', (c) => c.length));
  }
  assert.ok(counts.reduce((a, b) => a + b, 0) > 0, `people drawn per deck at frame 5: ${counts}`);
  const busiest = counts.indexOf(Math.max(...counts));
  await page.selectOption('#deck-select', { index: busiest });
  await page.$eval('#scrub', (s) => { s.value = '5'; s.dispatchEvent(new Event('input')); });
  await page.locator('#deck-plan').screenshot({ path: path.join(SHOTS, '03-deck-replay.png') });
  await page.click('#play');
  await until(page, 'the replay to advance past frame 5', () => Number(document.querySelector('#scrub').value) > 5);
  await page.click('#play');
  const after = Number(await page.inputValue('#scrub'));
  assert.ok(after > 5, `replay advanced to frame ${after}`);

  // The result survives a reload (the scenario id is in the URL).
  assert.match(page.url(), /scenario=[0-9a-f]+/);
  await page.reload();
  await page.waitForFunction(() => /95 %/.test(document.querySelector('#headline')?.textContent ?? ''), null, { timeout: 15000 });
  assert.deepEqual(pageErrors, []);
  await page.close();
});

test('growing list: the officer gives heel, rate and end; the answer says who is aboard at 20° and draws the list', async () => {
  const page = await open();
  await smallScenario(page);
  await page.check('input[name="list_mode"][value="growing"]');
  assert.equal(await page.isVisible('#f-heel'), false, 'the steady heel is hidden');
  await page.fill('#f-heel0', '12');
  await page.fill('#f-heel-rate', '61');
  await page.click('#submit');
  await until(page, 'the rate refused by its field', () => /heel_rate_deg_per_min: must be above 0 and at most 60/
    .test(document.querySelector('[id="e-list.heel_rate_deg_per_min"]')?.textContent ?? ''));
  await page.fill('#f-heel-rate', '10');
  await page.fill('#f-heel1', '30');
  await page.click('#submit');
  await until(page, 'the list headline', () => /As the list grows: .*(everyone out|aboard when the list reaches) \d+°/
    .test(document.querySelector('#list-headline')?.textContent ?? '')
    && document.querySelector('#job-status')?.textContent === 'done', null, 90000);
  await until(page, 'the list drawn over the share', () => document.querySelector('#plot-share path.list-line') !== null
    && !document.querySelector('#share-list-caption').hidden);
  assert.match(await page.textContent('#inputs'), /12° growing 10°\/min to 30°/);
  await page.locator('#plot-share').screenshot({ path: path.join(SHOTS, '03b-share-over-list.png') });
  // Asking again puts the growing list back in the form.
  await page.click('#ask-again');
  await until(page, 'the list back in the form', () => document.querySelector('#f-heel-rate').value === '10'
    && document.querySelector('input[name="list_mode"][value="growing"]').checked);
  assert.deepEqual(pageErrors, []);
  await page.close();
});

test('damage: the officer picks a breach; the answer draws heel, trim and sinkage against the evacuation, and the water on the deck plan', async () => {
  const page = await open();
  await smallScenario(page);
  await page.selectOption('#f-response', 'day');
  await until(page, 'the built-in ship\'s breaches offered', () => document.querySelectorAll('#f-breach option').length >= 2
    && !document.querySelector('#f-list-damage').disabled);
  await page.check('input[name="list_mode"][value="damage"]');
  assert.equal(await page.isVisible('#f-heel'), false, 'the steady heel is hidden');
  await page.selectOption('#f-breach', 'bow-collision');
  await page.fill('#f-critical-heel', '10');
  await page.check('#f-replay');
  await page.click('#submit');
  await until(page, 'the damage answer', () => !document.querySelector('#damage-card').hidden
    && /the list stays below 10°|the list reaches 10°/i.test(document.querySelector('#damage-headline')?.textContent ?? '')
    && document.querySelector('#job-status')?.textContent === 'done', null, 120000);
  await until(page, 'heel, trim and sinkage drawn', () => ['heel-line', 'trim-line', 'sinkage-line']
    .every((c) => document.querySelector(`#plot-flood path.${c}`) !== null));
  // The bow collision floods deck 1 from about 2:12 (docs/flooding.md) and never closes it.
  const table = await page.textContent('#damage-table');
  assert.match(table, /Deck 1water from 2:\d\d; deepest 0\.3\d m/);
  assert.match(table, /she settles/);
  assert.match(await page.textContent('#inputs'), /breach bow-collision; critical heel 10°/);
  // The replay's last frame is past 2:12 (people respond from 5 min): deck 1 shows water.
  await page.selectOption('#deck-select', '1');
  await until(page, 'the replay ready', () => Number(document.querySelector('#scrub').max) > 0);
  await page.evaluate(() => {
    const s = document.querySelector('#scrub');
    s.value = s.max;
    s.dispatchEvent(new Event('input', { bubbles: true }));
  });
  await until(page, 'water on deck 1', () => document.querySelectorAll('#deck-plan g.water polygon.water-wet').length > 0
    && !document.querySelector('#water-note').hidden);
  await page.locator('#deck-plan').screenshot({ path: path.join(SHOTS, '03c-deck1-water.png') });
  await page.locator('#damage-card').screenshot({ path: path.join(SHOTS, '03d-damage.png') });
  // At the start of the replay the deck is still dry.
  await page.evaluate(() => {
    const s = document.querySelector('#scrub');
    s.value = '0';
    s.dispatchEvent(new Event('input', { bubbles: true }));
  });
  await until(page, 'deck 1 dry at the alarm', () => document.querySelectorAll('#deck-plan g.water polygon').length === 0);
  // Asking again puts the damage case back in the form.
  await page.click('#ask-again');
  await until(page, 'the damage back in the form', () => document.querySelector('#f-breach').value === 'bow-collision'
    && document.querySelector('input[name="list_mode"][value="damage"]').checked
    && document.querySelector('#f-critical-heel').value === '10');
  assert.deepEqual(pageErrors, []);
  await page.close();
});

test('bad values: the server message appears by the field it names', async () => {
  const page = await open();
  await smallScenario(page);
  await page.fill('#f-reps', '0');
  await page.click('#submit');
  await page.waitForFunction(() => document.querySelector('#e-replications')?.textContent.length > 0);
  assert.match(await page.textContent('#e-replications'), /replications: must be between 1 and 1000, got 0/);
  assert.equal(await page.getAttribute('#f-reps', 'aria-invalid'), 'true');
  assert.ok(await page.$eval('#f-reps', (e) => e.closest('.field').classList.contains('invalid')));
  await page.fill('#f-reps', '2');
  await until(page, 'the error cleared', () => document.querySelector('#e-replications').textContent === '');
  assert.equal(await page.textContent('#e-replications'), '');

  await page.fill('#f-speed', '-5');
  await page.click('#submit');
  await page.waitForFunction(() => document.querySelector('#e-speed_kn')?.textContent.length > 0);
  assert.match(await page.textContent('#e-speed_kn'), /speed_kn: must be between 0 and 30 kn, got -5/);
  await page.locator('fieldset:has(#f-speed)').screenshot({ path: path.join(SHOTS, '04-error-speed.png') });
  await page.fill('#f-speed', '15');

  // Hs / Tp mode: a nested field.
  await page.check('input[name="sea_mode"][value="hs"]');
  await page.fill('#f-hs', '-1');
  await page.click('#submit');
  await page.waitForFunction(() => document.querySelector('[id="e-sea.hs_m"]')?.textContent.length > 0);
  assert.match(await page.textContent('[id="e-sea.hs_m"]'), /sea\.hs_m: must be/);
  assert.equal(await page.isVisible('#job'), false, 'no job was started');
  assert.deepEqual(pageErrors, []);
  await page.close();
});

test('sweep: p95 over speed × heading for two sea states, the advice highlighted, the polar diagram', async () => {
  const page = await open();
  await smallScenario(page);
  await page.fill('#s-points', '4, 5');
  await page.fill('#s-speeds', '5, 15');
  await page.fill('#s-headings', '0, 90');
  await page.fill('#s-reps', '2');
  await page.click('#sweep-submit');
  await page.waitForFunction(() => /8 of 8 points done/.test(document.querySelector('#sweep-status')?.textContent ?? ''),
    null, { timeout: 180000 });
  await until(page, 'eight sweep cells, one best per sea state, and the advice', () => {
    const tds = [...document.querySelectorAll('#sweep-table td')];
    return tds.length === 8 && tds.every((c) => /\d+ (s|min)/.test(c.textContent))
      && document.querySelectorAll('#sweep-table td.best').length === 2
      && document.querySelectorAll('#advice > div').length === 2
      && /p95/.test(document.querySelector('#advice')?.textContent ?? '');
  });
  // Each sea state's crew sentence: the number first, at most 25 words; the detail below.
  const heads = await page.$$eval('#advice > div > p:first-child', (ps) => ps.map((p) => p.textContent));
  for (const h of heads) {
    assert.match(h, /^(\d|Everyone out)/, h);
    assert.ok(h.split(/\s+/).length <= 25, `${h.split(/\s+/).length} words: ${h}`);
  }
  const cells = await page.$$eval('#sweep-table td', (t) => t.map((c) => c.textContent));
  assert.equal(cells.length, 8);
  assert.ok(cells.every((c) => /\d+ (s|min)/.test(c)), `cells: ${cells}`);
  assert.equal(await page.$$eval('#sweep-table td.best', (t) => t.length), 2);
  assert.match(await page.textContent('#advice'), /p95/);
  // The stable URL of the sweep.
  assert.match(page.url(), /sweep=[0-9a-f]+/);
  sweepId = new URL(page.url()).searchParams.get('sweep');

  // Polar diagram of the chosen sea state: one line per speed, each point with its
  // interval, the best ringed once, the paired margins in words beneath.
  await until(page, 'the polar diagram with two speeds and its advice', () => {
    const svg = document.querySelector('#polar svg');
    return svg && svg.querySelectorAll(':scope > g.series').length === 2
      && svg.querySelectorAll(':scope > g.series circle.pt').length === 4
      && svg.querySelectorAll('circle.best-ring').length === 1
      && document.querySelectorAll('#polar-advice li').length === 3;
  });
  const seas = await page.$$eval('#polar-sea option', (o) => o.map((x) => x.value));
  assert.deepEqual(seas, ['4', '5']);
  // An interval bar for every point whose p95 interval the runs bound.
  const bounded = await page.evaluate(async (id) => {
    const v = await (await fetch(`/api/v1/sweeps/${id}`)).json();
    const sea = Number(document.querySelector('#polar-sea').value);
    return v.points.filter((p) => p.sea_points === sea && p.p95_ci95?.[0] != null && p.p95_ci95?.[1] != null).length;
  }, sweepId);
  assert.equal(await page.$$eval('#polar svg line.ci', (l) => l.length), bounded);
  const words = await page.textContent('#polar-advice');
  assert.match(words, /paired 95 % CI/);
  assert.match(words, /(slower than the best beyond the noise|no clear difference|not resolved yet)/);
  const first = await page.textContent('#polar-advice .polar-head');
  const other = (await page.inputValue('#polar-sea')) === '4' ? '5' : '4';
  await page.selectOption('#polar-sea', other);
  await until(page, 'the polar diagram of the other sea state', (f) => {
    const h = document.querySelector('#polar-advice .polar-head')?.textContent ?? '';
    // The number first, then the sea state (the crew's headline, at most 25 words).
    return h !== f && /^(\d|Everyone out).*, \d points: /.test(h) && h.split(/\s+/).length <= 25
      && document.querySelectorAll('#polar svg circle.best-ring').length === 1;
  }, first);
  await page.locator('#compare').screenshot({ path: path.join(SHOTS, '05-sweep.png') });
  await page.close();
});

test('night watch theme is remembered; tablet layout has no horizontal overflow', async () => {
  let page = await open();
  await page.click('#theme-toggle');
  await until(page, 'the dark theme', () => document.documentElement.dataset.theme === 'dark');
  assert.equal(await page.getAttribute('html', 'data-theme'), 'dark');
  await page.close();
  page = await open({ width: 768, height: 1024 });
  assert.equal(await page.getAttribute('html', 'data-theme'), 'dark');
  assert.equal(await page.getAttribute('#theme-toggle', 'aria-pressed'), 'true');
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  assert.ok(overflow <= 0, `horizontal overflow ${overflow}px`);
  await shot(page, '06-tablet-dark');
  // A finished scenario in the dark theme (the first one submitted by this run).
  await smallScenario(page);
  await page.click('#submit');
  await page.waitForFunction(() => /95 %/.test(document.querySelector('#headline')?.textContent ?? ''), null, { timeout: 90000 });
  await shot(page, '07-tablet-dark-answer');
  await page.click('#theme-toggle');
  await until(page, 'the light theme', () => document.documentElement.dataset.theme === 'light');
  assert.equal(await page.getAttribute('html', 'data-theme'), 'light');
  await page.close();
});

// ------------------------------------------------------------------ second watch

import { execFileSync } from 'node:child_process';

/** A measured-motion record as `shipevac motion --csv` writes one: 60 s at 10 Hz. */
function motionCsv() {
  const rows = ['t,roll_deg,pitch_deg,heave'];
  for (let k = 0; k <= 600; k++) {
    const t = k / 10, w = 2 * Math.PI;
    rows.push(`${t.toFixed(1)},${(3 * Math.sin((w * t) / 9)).toFixed(4)},${(0.8 * Math.sin((w * t) / 6)).toFixed(4)},${(0.4 * Math.sin((w * t) / 7)).toFixed(4)}`);
  }
  return rows.join('\n') + '\n';
}

const ROOT = path.resolve(path.dirname(new URL(import.meta.url).pathname), '../..');
const roomShip = () => JSON.parse(fs.readFileSync(path.join(ROOT, 'examples/verification/imo-04.json'), 'utf8')).ship;

test('deck plan: wheel, drag, keyboard and pinch zoom; all decks stacked with people on the stairs', async () => {
  const page = await open();
  // The ship whose muster is on the embarkation deck: people from the cabin decks take
  // the stairs.
  await page.selectOption('#f-ship', 'builtin:costa-allegra-embarkation');
  await page.selectOption('#f-points', '5');
  await page.fill('#f-count', '40');
  await page.selectOption('#f-response', 'all_at_once');
  await page.fill('#f-reps', '1');
  await page.click('#submit');
  await page.waitForFunction(() => /95 % of runs evacuated within/.test(document.querySelector('#headline')?.textContent ?? ''),
    null, { timeout: 120000 });
  await until(page, 'the deck plan and the replay', () => document.querySelector('#deck-plan svg g.agents')
    && !document.querySelector('#replay').hidden);
  stairScenario = new URL(page.url()).searchParams.get('scenario');
  const zoom = () => page.$eval('#deck-plan', (d) => Number(d.dataset.zoom));
  const vb = () => page.$eval('#deck-plan svg', (s) => s.getAttribute('viewBox').split(' ').map(Number));
  assert.equal(await zoom(), 1);
  // Mouse wheel over the plan zooms about the pointer.
  await page.locator('#deck-plan').scrollIntoViewIfNeeded();
  const box = await page.locator('#deck-plan svg').boundingBox();
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height / 2);
  await page.mouse.wheel(0, -400);
  await until(page, 'zoomed in by the wheel', () => Number(document.querySelector('#deck-plan').dataset.zoom) > 1.2);
  // Drag pans.
  const before = await vb();
  await page.mouse.down();
  await page.mouse.move(box.x + box.width * 0.3 + 120, box.y + box.height / 2 + 10, { steps: 6 });
  await page.mouse.up();
  await until(page, 'panned by the drag', (x0) => Number(document.querySelector('#deck-plan svg').getAttribute('viewBox').split(' ')[0]) < x0 - 1, before[0]);
  // Keyboard: 0 fits, + zooms, arrows pan, − zooms out.
  await page.focus('#deck-plan');
  await page.keyboard.press('0');
  await until(page, 'fit', () => document.querySelector('#deck-plan').dataset.zoom === '1.00');
  await page.keyboard.press('+');
  await page.keyboard.press('+');
  await until(page, 'zoomed by +', () => Number(document.querySelector('#deck-plan').dataset.zoom) > 1.5);
  const k0 = await vb();
  await page.keyboard.press('ArrowRight');
  await until(page, 'panned by the arrow key', (x0) => Number(document.querySelector('#deck-plan svg').getAttribute('viewBox').split(' ')[0]) > x0, k0[0]);
  await page.keyboard.press('-');
  await until(page, 'zoomed out by −', () => Number(document.querySelector('#deck-plan').dataset.zoom) < 1.5);
  assert.match(await page.textContent('#zoom-level'), /×/);
  // Touch: two pointers moving apart zoom in (pointer events, as a tablet sends them).
  await page.keyboard.press('0');
  await page.evaluate(() => {
    const c = document.querySelector('#deck-plan');
    const b = c.querySelector('svg').getBoundingClientRect();
    const y = b.top + b.height / 2, x = b.left + b.width / 2;
    const ev = (type, id, px) => c.dispatchEvent(new PointerEvent(type, { pointerId: id, pointerType: 'touch', clientX: px, clientY: y, bubbles: true, isPrimary: id === 1 }));
    ev('pointerdown', 1, x - 20); ev('pointerdown', 2, x + 20);
    for (let i = 1; i <= 5; i++) { ev('pointermove', 1, x - 20 - 12 * i); ev('pointermove', 2, x + 20 + 12 * i); }
    ev('pointerup', 1, x - 80); ev('pointerup', 2, x + 80);
  });
  await until(page, 'zoomed in by the pinch', () => Number(document.querySelector('#deck-plan').dataset.zoom) > 2);

  // All decks at once, stairs between them, and people on the stairs.
  await page.click('#zoom-reset');
  await page.selectOption('#deck-layout', 'all');
  await until(page, 'eight decks stacked with the stairs between', () => {
    const svg = document.querySelector('#deck-plan svg[data-layout="all"]');
    return svg && svg.querySelectorAll('g.deck').length === 8 && svg.querySelectorAll('line.stair-link').length > 8;
  });
  // Scrub to the first frame where someone on a stair is drawn between two decks (above
  // the top of one deck's band and below the bottom of the next), not on a deck.
  const frame = await page.evaluate(() => {
    const s = document.querySelector('#scrub');
    const bands = [...document.querySelectorAll('#deck-plan svg g.deck g.geom')].map((g) => {
      const b = g.getBBox(); const t = g.parentNode.transform.baseVal.consolidate()?.matrix.f ?? 0;
      return [b.y + t, b.y + b.height + t];
    });
    for (let i = 0; i <= Number(s.max); i++) {
      s.value = String(i); s.dispatchEvent(new Event('input'));
      const between = [...document.querySelectorAll('#deck-plan svg g.stair-agents circle:not([display])')]
        .some((c) => { const y = Number(c.getAttribute('cy')); return !bands.some(([a, b]) => y >= a && y <= b); });
      if (between) return i;
    }
    return -1;
  });
  assert.ok(frame >= 0, 'a frame with a person on a stair drawn between two decks');
  const onStairs = await page.$$eval('#deck-plan svg g.stair-agents circle:not([display])', (c) => c.length);
  assert.ok(onStairs >= 1, `people drawn on stairs: ${onStairs}`);
  assert.match(await page.textContent('#replay-count'), /[1-9]\d* on stairs/);
  await page.locator('#deck-plan').screenshot({ path: path.join(SHOTS, '08-decks-stacked-stairs.png') });
  assert.deepEqual(pageErrors, []);
  await page.close();
});

test('history: past scenarios and sweeps listed newest first, each opening its answer at a stable URL', async () => {
  const page = await open();
  await until(page, 'scenarios and a sweep in the history', () => {
    const rows = [...document.querySelectorAll('#history-body tr')];
    return rows.some((r) => r.dataset.kind === 'sweep') && rows.filter((r) => r.dataset.kind === 'scenario').length >= 2;
  });
  const rows = await page.$$eval('#history-body tr', (rs) => rs.map((r) => ({
    kind: r.dataset.kind, id: r.dataset.id, href: r.querySelector('a').getAttribute('href'),
    cells: [...r.cells].map((c) => c.textContent.trim()),
  })));
  assert.equal(rows[0].id, stairScenario, 'the newest first');
  const sweep = rows.find((r) => r.kind === 'sweep');
  assert.equal(sweep.id, sweepId);
  assert.equal(sweep.href, `/?sweep=${sweepId}`);
  assert.match(sweep.cells[2], /4, 5 points/);
  assert.match(sweep.cells[6], /best \d/);
  const sc = rows.find((r) => r.kind === 'scenario' && r.cells[5].startsWith('done'));
  assert.equal(sc.href, `/?scenario=${sc.id}`);
  assert.match(sc.cells[1], /Costa Allegra/);
  assert.match(sc.cells[2], /sea state \d points/);
  assert.match(sc.cells[6], /\d+ (s|min)/);
  await shot(page, '09-history');
  // Filters: only done runs.
  await page.selectOption('#h-status', 'done');
  await until(page, 'only done runs', () => {
    const b = [...document.querySelectorAll('#history-body tr .badge')];
    return b.length > 0 && b.every((x) => x.textContent === 'done');
  });
  // A scenario's link opens its answer.
  await page.click(`#history-body tr[data-id="${sc.id}"] a`);
  await page.waitForURL(new RegExp(`scenario=${sc.id}`));
  await page.waitForSelector('body[data-ready="true"]');
  await until(page, 'the answer of the linked scenario', (id) => /95 % of runs/.test(document.querySelector('#headline').textContent)
    && document.querySelector('#inputs').textContent.includes(id), sc.id);
  // Ask again: the answer's inputs go back in the form, to change one and ask.
  const asked = (await (await fetch(`${BASE}/api/v1/scenarios/${sc.id}`)).json()).scenario;
  await page.fill('#f-speed', '3');
  await page.fill('#f-count', '7');
  await page.click('#ask-again');
  await until(page, 'the form filled from the answer', (s) => document.querySelector('#f-speed').value === String(s.speed_kn)
    && document.querySelector('#f-count').value === String(s.population.count), asked);
  assert.equal(await page.inputValue('#f-heading'), String(asked.heading_deg));
  assert.equal(await page.inputValue('#f-points'), String(asked.sea.points));
  assert.equal(await page.inputValue('#f-reps'), String(asked.replications));
  assert.equal(await page.inputValue('#f-seed'), String(asked.seed));
  assert.equal(await page.inputValue('#f-response'), asked.population.response);
  assert.match(await page.textContent('#ask-filled'), new RegExp(`scenario ${sc.id}.*change what you want`));
  assert.match(await page.textContent('#heading-words'), new RegExp(`Waves from ${asked.heading_deg}°`));
  // A sweep's link opens its table, polar diagram and advice.
  await page.goto(`${BASE}/?sweep=${sweepId}`);
  await page.waitForSelector('body[data-ready="true"]');
  await until(page, 'the linked sweep', () => document.querySelectorAll('#sweep-table td').length === 8
    && document.querySelectorAll('#polar svg circle.best-ring').length === 1
    && /8 of 8 points done/.test(document.querySelector('#sweep-status').textContent));
  assert.equal(await page.inputValue('#s-points'), '4, 5');
  assert.deepEqual(pageErrors, []);
  await page.close();
});

/** pdftotext / pdfinfo (poppler-utils, installed by run.sh) of a PDF file. */
// -raw: in the order the page drew it, so a table row's cells stay together.
const pdfText = (f) => execFileSync('pdftotext', ['-raw', f, '-'], { encoding: 'utf8' });
function pdfInfo(f) {
  const out = execFileSync('pdfinfo', [f], { encoding: 'utf8' });
  return { pages: Number(/Pages:\s+(\d+)/.exec(out)?.[1]), size: /Page size:\s+(.*)/.exec(out)?.[1] ?? '' };
}

test('printable report: the answer and the sweep print as A4 PDFs with every part and no controls', async () => {
  const page = await open();
  await page.goto(`${BASE}/?scenario=${stairScenario}&sweep=${sweepId}`);
  await page.waitForSelector('body[data-ready="true"]');
  await until(page, 'the answer and the sweep drawn', () => /95 %/.test(document.querySelector('#headline').textContent)
    && document.querySelector('#deck-plan svg g.heat') && document.querySelector('#plot-kde svg')
    && document.querySelectorAll('#polar svg circle.best-ring').length === 1
    && /shipevac \d/.test(document.querySelector('#inputs').textContent));
  assert.equal(await page.isVisible('#print-answer'), true);
  assert.equal(await page.isVisible('#print-sweep'), true);
  const print = async (what) => {
    await page.evaluate((w) => { document.body.dataset.print = w; }, what);
    const f = path.join(SHOTS, `report-${what}.pdf`);
    await page.pdf({ path: f, preferCSSPageSize: true, printBackground: true });
    await page.evaluate(() => { delete document.body.dataset.print; });
    return f;
  };
  const controls = /Estimate evacuation time|Night watch|Print report|Run the sweep|Show older runs|Keep a replay/;
  const a = await print('answer');
  const ai = pdfInfo(a);
  assert.match(ai.size, /^59[45](\.\d+)? x 84[12](\.\d+)? pts \(A4\)/);
  assert.ok(ai.pages >= 1 && ai.pages <= 6, `answer report pages: ${ai.pages}`);
  const at = pdfText(a).replace(/\s+/g, ' ');
  for (const want of [/95 % of runs evacuated within/, /IMO assessment/, /R: awareness \(response\) time/,
    /T: travel time \(p95 of all runs\)/, /E \+ L: embarkation and launching/, /1\.25 × \(R \+ T\)/, /2\/3 × \(E \+ L\)/,
    /Total: 1\.25 \(R \+ T\) \+ 2\/3 \(E \+ L\)/, /n: the limit/, /Verdict not assessed: 1 of 50 runs/, /Worst places/,
    /Seed 1/, /shipevac 0\.\d+\.\d+/, /Waves from 30° off the bow/, /sea state 5 points/, /40 people/,
    // Text of the SVG plots: they are in the PDF as vectors, not pictures.
    /evacuation time \(min:s\)/, /time since alarm/]) {
    assert.match(at, want, `answer report lacks ${want}`);
  }
  assert.doesNotMatch(at, controls);
  assert.doesNotMatch(at, /Polar diagram/, 'the answer report is the answer only');
  const s = await print('sweep');
  const si = pdfInfo(s);
  assert.match(si.size, /A4/);
  assert.ok(si.pages >= 1 && si.pages <= 4, `sweep report pages: ${si.pages}`);
  const st = pdfText(s).replace(/\s+/g, ' ');
  for (const want of [/Compare: speed × heading/, /Sea states 4 points, 5 points/, /Speeds 5 kn, 15 kn/,
    /Polar diagram/, /head seas/, /following seas/, /best/, /paired 95 % CI/, /95 % CI/, /Seed \d+/,
    /shipevac 0\.\d+\.\d+/, /4 points:/, /5 points:/]) {
    assert.match(st, want, `sweep report lacks ${want}`);
  }
  assert.doesNotMatch(st, controls);
  assert.doesNotMatch(st, /IMO assessment/, 'the sweep report is the sweep only');
  // What the print stylesheet shows, as a picture of the first page.
  await page.emulateMedia({ media: 'print' });
  await page.evaluate(() => { document.body.dataset.print = 'answer'; });
  await page.setViewportSize({ width: 794, height: 1123 });
  await shot(page, '10-print-answer');
  await page.emulateMedia({ media: 'screen' });
  assert.deepEqual(pageErrors, []);
  await page.close();
});

test('own ship: every problem of a bad file listed with its path; a good one drawn and offered in the form', async () => {
  const page = await open();
  await page.click('#own-ship summary');
  const bad = roomShip();
  bad.decks[0].exits[0].segment = [[20, 20], [21, 20]];
  bad.decks[0].walkable[0].outer = [[0, 0], [8, 5], [8, 0], [0, 5]];
  await page.setInputFiles('#f-ship-file', { name: 'broken.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(bad)) });
  await until(page, 'the problems listed', () => !document.querySelector('#ship-problems').hidden
    && document.querySelectorAll('#ship-problems li').length >= 1);
  const problems = await page.$$eval('#ship-problems li', (l) => l.map((x) => [x.querySelector('code').textContent, x.textContent]));
  assert.ok(problems.every(([p]) => /^(ship\.)?decks\[0\]/.test(p)), `paths: ${JSON.stringify(problems)}`);
  assert.match(await page.textContent('#ship-upload-status'), /broken\.json was not accepted: \d+ problem/);
  assert.equal(await page.isVisible('#ship-preview'), false);
  await page.locator('#own-ship').screenshot({ path: path.join(SHOTS, '11-own-ship-problems.png') });
  // Not JSON at all: one problem, the server's message.
  await page.setInputFiles('#f-ship-file', { name: 'notes.json', mimeType: 'application/json', buffer: Buffer.from('deck 1: cabins') });
  await until(page, 'the parse error', () => /notes\.json was not accepted/.test(document.querySelector('#ship-upload-status').textContent)
    && document.querySelectorAll('#ship-problems li').length === 1);
  const good = roomShip();
  good.name = `Drill room ${Date.now()}`;
  await page.setInputFiles('#f-ship-file', { name: 'room.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(good)) });
  await until(page, 'the ship accepted, drawn and chosen', () => /Accepted/.test(document.querySelector('#ship-upload-status').textContent)
    && document.querySelector('#ship-preview svg path.walk') && /^ship:/.test(document.querySelector('#f-ship').value));
  const chosen = await page.$eval('#f-ship', (s) => s.selectedOptions[0].textContent);
  assert.equal(chosen, `${good.name} (uploaded)`);
  assert.equal(await page.getAttribute('#ship-preview', 'data-decks'), String(good.decks.length));
  assert.equal(await page.isVisible('#ship-problems'), false);
  const inHistoryFilter = await page.$$eval('#h-ship option', (o) => o.map((x) => x.textContent));
  assert.ok(inHistoryFilter.includes(good.name));
  await page.locator('#ask').screenshot({ path: path.join(SHOTS, '12-own-ship-accepted.png') });
  assert.deepEqual(pageErrors.filter((e) => !/status of 400/.test(e)), []);
  pageErrors.length = 0;
  await page.close();
});

const dxfFixture = (name) => path.join(ROOT, 'tests/data/dxf', name);

test('own ship from a DXF drawing: its problems listed by layer and handle; its units asked for; a good one drawn', async () => {
  const page = await open();
  await page.click('#own-ship summary');
  assert.equal(await page.isVisible('#f-ship-units'), false);
  // The broken fixture: every problem says its layer and its entity's handle.
  await page.setInputFiles('#f-ship-file', dxfFixture('broken.dxf'));
  await until(page, 'the drawing\'s problems listed', () => !document.querySelector('#ship-problems').hidden
    && document.querySelectorAll('#ship-problems li').length >= 4);
  assert.match(await page.textContent('#ship-upload-status'), /broken\.dxf was not accepted: \d+ problems/);
  const items = await page.$$eval('#ship-problems li', (l) => l.map((x) => [...x.querySelectorAll('code')].map((c) => c.textContent).concat(x.textContent)));
  assert.ok(items.every(([layer, handle, text]) => /^layer \S/.test(layer) && /^handle [0-9A-F]+$/.test(handle) && / at \(-?[\d.]+, -?[\d.]+\): /.test(text)),
    `problems: ${JSON.stringify(items)}`);
  const handles = items.map(([, h]) => h);
  for (const h of ['2F', '31', '32', '33']) assert.ok(handles.includes(`handle ${h}`), `handle ${h}: ${handles}`);
  assert.equal(await page.isVisible('#ship-preview'), false);
  await page.locator('#own-ship').screenshot({ path: path.join(SHOTS, '11b-own-ship-dxf-problems.png') });
  // The millimetre deck with its $INSUNITS taken out: the units are asked for, then given.
  const unitless = fs.readFileSync(dxfFixture('mm-deck.dxf'), 'utf8').replace(/\$INSUNITS\r?\n 70\r?\n4\r?\n/, '$INSUNITS\n 70\n0\n');
  assert.ok(/\$INSUNITS\n 70\n0\n/.test(unitless));
  await page.setInputFiles('#f-ship-file', { name: 'lounge.dxf', mimeType: 'application/octet-stream', buffer: Buffer.from(unitless) });
  await until(page, 'the units asked for', () => /lounge\.dxf was not accepted.*units/.test(document.querySelector('#ship-upload-status').textContent)
    && !document.querySelector('#ship-units-box').hidden);
  assert.equal(await page.textContent('#ship-problems li code'), 'units');
  await page.selectOption('#f-ship-units', 'mm');
  await until(page, 'the drawing accepted, drawn and chosen', () => /Accepted/.test(document.querySelector('#ship-upload-status').textContent)
    && document.querySelector('#ship-preview svg path.walk') && /^ship:/.test(document.querySelector('#f-ship').value));
  assert.equal(await page.getAttribute('#ship-preview', 'data-decks'), '1');
  // The fixture itself, named after its file (the units chosen agree with its own).
  await page.setInputFiles('#f-ship-file', dxfFixture('mm-deck.dxf'));
  await until(page, 'the fixture accepted and drawn', () => /Accepted: “mm-deck”/.test(document.querySelector('#ship-upload-status').textContent)
    && document.querySelector('#ship-preview svg path.walk'));
  const chosen = await page.$eval('#f-ship', (s) => s.selectedOptions[0].textContent);
  assert.equal(chosen, 'mm-deck (uploaded)');
  assert.equal(await page.getAttribute('#ship-preview', 'data-decks'), '1');
  assert.equal(await page.isVisible('#ship-problems'), false);
  await page.locator('#ask').screenshot({ path: path.join(SHOTS, '12b-own-ship-dxf-accepted.png') });
  assert.deepEqual(pageErrors, []);
  await page.close();
});

test('measured motion: a pasted record is the sea of a scenario; a broken one is refused by its field', async () => {
  const page = await open();
  await smallScenario(page);
  await page.fill('#f-reps', '1');
  await page.check('input[name="sea_mode"][value="record"]');
  assert.equal(await page.isVisible('#f-record'), true);
  assert.equal(await page.isVisible('#f-points'), false);
  // Broken: no heave column.
  await page.fill('#f-record', 't,roll_deg,pitch_deg\n0,0,0\n0.1,0.1,0\n0.2,0.2,0\n');
  await page.click('#submit');
  await until(page, 'the record refused under its field', () => (document.querySelector('[id="e-sea.record"]')?.textContent.length ?? 0) > 0);
  assert.match(await page.textContent('[id="e-sea.record"]'), /sea\.record/);
  assert.equal(await page.isVisible('#job'), false, 'no job was started');
  await page.setInputFiles('#f-record-file', { name: 'mru-watch.csv', mimeType: 'text/csv', buffer: Buffer.from(motionCsv()) });
  await until(page, 'the file read into the box', () => document.querySelector('#f-record').value.startsWith('t,roll_deg')
    && document.querySelector('#f-record-name').value === 'mru-watch'
    && /601 rows, 1 min 00 s long/.test(document.querySelector('#record-info').textContent));
  await page.locator('fieldset:has(#f-record)').screenshot({ path: path.join(SHOTS, '13-measured-motion.png') });
  await page.click('#submit');
  await page.waitForFunction(() => /95 % of runs evacuated within/.test(document.querySelector('#headline')?.textContent ?? ''),
    null, { timeout: 120000 });
  await until(page, 'the answer naming the record', () => /measured motion: mru-watch/.test(document.querySelector('#inputs').textContent)
    && /Roll/.test(document.querySelector('#motion').textContent));
  await until(page, 'the run in the history with its record', () => [...document.querySelectorAll('#history-body tr')]
    .some((r) => /measured motion: mru-watch/.test(r.textContent)));
  // A record uploaded through the API (a logger's script) is offered in the form's list;
  // a run on it sends only its id, and "Ask again" chooses it again.
  const up = await fetch(`${BASE}/api/v1/motion-records`, {
    method: 'POST', headers: { 'content-type': 'application/json' },
    body: JSON.stringify({ name: 'bridge MRU', csv: motionCsv() }),
  });
  assert.ok(up.ok, `upload: ${up.status}`);
  const rec = await up.json();
  await page.reload();
  await page.waitForSelector('body[data-ready="true"]');
  await until(page, 'the uploaded record in the list', (id) => [...document.querySelectorAll('#f-record-stored option')]
    .some((o) => o.value === id && o.textContent === `bridge MRU · 1 min 00 s, 601 rows · ${id}`), rec.id);
  await page.check('input[name="sea_mode"][value="record"]');
  await page.selectOption('#f-record-stored', rec.id);
  assert.equal(await page.isVisible('#f-record'), false, 'no paste box for a stored record');
  await page.fill('#f-speed', '10');
  await page.click('#submit');
  await until(page, 'the answer at 10 kn on the uploaded record', () => {
    const t = document.querySelector('#inputs').textContent;
    return /measured motion: bridge MRU/.test(t) && /10 kn/.test(t)
      && /95 % of runs evacuated within/.test(document.querySelector('#headline').textContent);
  }, null, 120000);
  const id = new URL(page.url()).searchParams.get('scenario');
  const asked = (await (await fetch(`${BASE}/api/v1/scenarios/${id}`)).json()).scenario;
  assert.deepEqual(asked.sea.record, { id: rec.id });
  await until(page, 'the run in the history by its record\'s name', () => [...document.querySelectorAll('#history-body tr')]
    .some((r) => /measured motion: bridge MRU/.test(r.textContent)));
  await page.selectOption('#f-record-stored', '');
  await page.check('input[name="sea_mode"][value="points"]');
  await page.click('#ask-again');
  await until(page, 'the stored record chosen again', (rid) => document.querySelector('input[name="sea_mode"][value="record"]').checked
    && document.querySelector('#f-record-stored').value === rid && document.querySelector('#record-new').hidden, rec.id);
  assert.deepEqual(pageErrors, []);
  await page.close();
});

test('screenshots: laptop and tablet, light and dark, no horizontal overflow', async () => {
  for (const [size, viewport] of [['laptop', { width: 1366, height: 900 }], ['tablet', { width: 768, height: 1024 }]]) {
    for (const theme of ['light', 'dark']) {
      const page = await open(viewport);
      await page.evaluate((t) => { document.documentElement.dataset.theme = t; }, theme);
      await page.goto(`${BASE}/?scenario=${stairScenario}&sweep=${sweepId}`);
      await page.evaluate((t) => { localStorage.setItem('shipevac-theme', t); }, theme);
      await page.reload();
      await page.waitForSelector('body[data-ready="true"]');
      await until(page, 'everything drawn', (t) => document.documentElement.dataset.theme === t
        && /95 %/.test(document.querySelector('#headline').textContent)
        && document.querySelector('#deck-plan svg g.heat')
        && document.querySelectorAll('#polar svg circle.best-ring').length === 1
        && document.querySelectorAll('#history-body tr').length > 0, theme);
      // One deck on a tablet is folded in two (aft half above the forward half), at twice
      // the laptop's plan scale per plan width, instead of an 80 px strip.
      await page.locator('#deck-plan').scrollIntoViewIfNeeded();
      const plan = await page.$eval('#deck-plan svg', (s) => ({
        folded: s.dataset.folded === 'true', h: s.getBoundingClientRect().height, w: s.getBoundingClientRect().width,
        vbw: Number(s.getAttribute('viewBox').split(' ')[2]),
      }));
      assert.equal(plan.folded, size === 'tablet', `${size}: folded ${plan.folded}`);
      if (size === 'tablet') {
        assert.ok(plan.h >= 180, `tablet plan ${plan.h.toFixed(0)} px high`);
        assert.ok(plan.w / plan.vbw >= 6, `tablet plan ${(plan.w / plan.vbw).toFixed(1)} px/m`);
        await page.locator('#deck-plan').screenshot({ path: path.join(SHOTS, `22-${size}-${theme}-deck-folded.png`) });
      }
      await page.selectOption('#deck-layout', 'all');
      await page.$eval('#scrub', (s) => { s.value = String(Math.floor(Number(s.max) / 3)); s.dispatchEvent(new Event('input')); });
      const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
      assert.ok(overflow <= 0, `${size} ${theme}: horizontal overflow ${overflow}px`);
      await shot(page, `20-${size}-${theme}`);
      await page.locator('#compare').screenshot({ path: path.join(SHOTS, `21-${size}-${theme}-compare.png`) });
      await page.locator('#deck-plan').screenshot({ path: path.join(SHOTS, `22-${size}-${theme}-decks.png`) });
      await page.locator('#history').screenshot({ path: path.join(SHOTS, `23-${size}-${theme}-history.png`) });
      await page.close();
    }
  }
  assert.deepEqual(pageErrors, []);
});

test('damage sweep: "muster now, or in ten minutes?" — one table, advice and polar per alarm', async () => {
  const page = await open();
  await smallScenario(page);
  await until(page, 'the built-in ship\'s breaches offered', () => document.querySelectorAll('#f-breach option').length >= 2
    && !document.querySelector('#f-list-damage').disabled);
  await page.check('input[name="list_mode"][value="damage"]');
  await page.selectOption('#f-breach', 'two-compartments-amidships');
  await page.fill('#s-points', '5');
  await page.fill('#s-speeds', '10');
  await page.fill('#s-headings', '0, 90');
  await page.fill('#s-alarms', '0, 10');
  await page.fill('#s-reps', '2');
  await page.click('#sweep-submit');
  await page.waitForFunction(() => /4 of 4 points done/.test(document.querySelector('#sweep-status')?.textContent ?? ''),
    null, { timeout: 180000 });
  await until(page, 'a table, a best and an advice per alarm', () => {
    const heads = [...document.querySelectorAll('#sweep-table tr:first-child th:first-child, #sweep-table th:not([scope])')]
      .map((t) => t.textContent);
    return document.querySelectorAll('#sweep-table td').length === 4
      && document.querySelectorAll('#sweep-table td.best').length === 2
      && document.querySelectorAll('#advice > div').length === 2
      && heads.some((h) => /muster at the breach/.test(h)) && heads.some((h) => /muster 10 min after the breach/.test(h));
  });
  const advice = await page.$$eval('#advice > div > p:first-child', (ps) => ps.map((p) => p.textContent));
  assert.ok(advice.some((a) => /muster at once/.test(a)) && advice.some((a) => /muster \+10 min/.test(a)), advice.join(' | '));
  for (const h of advice) assert.ok(h.split(/\s+/).length <= 25, `${h.split(/\s+/).length} words: ${h}`);
  const opts = await page.$$eval('#polar-sea option', (o) => o.map((x) => [x.value, x.textContent]));
  assert.deepEqual(opts.map((o) => o[0]), ['5|0', '5|600']);
  await page.selectOption('#polar-sea', '5|600');
  await until(page, 'the polar of the late alarm', () => /muster \+10 min/.test(document.querySelector('#polar-advice .polar-head')?.textContent ?? '')
    && document.querySelectorAll('#polar svg circle.best-ring').length === 1);
  assert.match(await page.textContent('#sweep-inputs'), /Muster after the breach0 min, 10 min/);
  assert.deepEqual(pageErrors, []);
  await page.close();
});

test('assessment: the four IMO cases on an uploaded ship, each station\'s arrivals drawn, reopened by its URL and printed', async () => {
  const page = await open();
  const ship = JSON.parse(fs.readFileSync(path.join(ROOT, 'tests/data/muster-corridor/ship.json'), 'utf8'));
  ship.name = `Muster corridor ${Date.now()}`;
  await page.click('#own-ship summary');
  await page.setInputFiles('#f-ship-file', { name: 'corridor.json', mimeType: 'application/json', buffer: Buffer.from(JSON.stringify(ship)) });
  await until(page, 'the ship chosen', () => /^ship:/.test(document.querySelector('#f-ship').value));
  // A bad value: the server's message by its field.
  await page.fill('#a-runs', '0');
  await page.click('#assess-submit');
  await until(page, 'the runs field marked', () => /1–500/.test(document.querySelector('#e3-runs').textContent));
  await page.fill('#a-runs', '12');
  await page.click('#assess-submit');
  await until(page, 'the four cases reported', () => document.querySelectorAll('#assess-table tbody tr').length === 4
    && /not assessed/.test(document.querySelector('#assess-verdict').textContent), null, 120000);
  const cases = await page.$$eval('#assess-table tbody th', (t) => t.map((x) => x.textContent));
  assert.deepEqual(cases, ['night', 'day', 'night, secondary', 'day, secondary']);
  const verdicts = await page.$$eval('#assess-table tbody td:last-child', (t) => t.map((x) => x.textContent));
  for (const v of verdicts) assert.match(v, /^not assessed \(12 of 50 runs; estimate \d+ min of 60\)$/);
  // One arrival curve per station and one for the crew, in each case's card.
  assert.equal(await page.$$eval('#assess-curves .card', (c) => c.length), 4);
  const keys = await page.$$eval('#assess-curves .card:first-child .arrival-key li', (l) => l.map((x) => x.textContent));
  assert.deepEqual(keys, ['station S (deck d): 8', 'crew at their duty stations: 2']);
  assert.equal(await page.$$eval('#assess-curves svg path.aline', (p) => p.length), 8);
  // The congestion map of the worst case on the deck plan, any case on choice.
  await until(page, 'the congestion map drawn', () => document.querySelector('#assess-plan svg')
    && document.querySelectorAll('#assess-case option').length === 4 && document.querySelector('#assess-ranked tr'));
  assert.equal(await page.$eval('#assess-case', (s) => s.value), 'night');
  await page.selectOption('#assess-case', 'day');
  await until(page, 'the day case drawn', () => document.querySelector('#assess-plan svg[data-deck="d"]'));
  const id = new URL(page.url()).searchParams.get('assessment');
  assert.match(id ?? '', /^[0-9a-f]{16}$/);
  await page.locator('#assess').screenshot({ path: path.join(SHOTS, '14-assessment.png') });
  // The URL reopens it; the history lists it.
  await page.goto(`${BASE}/?assessment=${id}`);
  await page.waitForSelector('body[data-ready="true"]');
  await until(page, 'the assessment reopened', () => document.querySelectorAll('#assess-table tbody tr').length === 4
    && document.querySelector('#a-runs').value === '12');
  await until(page, 'the history row', (i) => !!document.querySelector(`#history-body tr[data-kind="assessment"][data-id="${i}"]`), id);
  // Its report prints on its own.
  await page.evaluate(() => { document.body.dataset.print = 'assess'; });
  const f = path.join(SHOTS, 'report-assess.pdf');
  await page.pdf({ path: f, preferCSSPageSize: true, printBackground: true });
  await page.evaluate(() => { delete document.body.dataset.print; });
  assert.match(pdfInfo(f).size, /A4/);
  const text = pdfText(f).replace(/\s+/g, ' ');
  for (const want of [/Assess: the IMO evacuation analysis/, /night, secondary/, /day, secondary/, /1\.25 \(R \+ T\) \+ 2\/3 \(E \+ L\)/,
    /Runs per case 12/, /Seed 1/, /shipevac 0\.\d+\.\d+/, /people arrived/, /time since the alarm/, /E \+ L from the muster list/,
    /Congestion, night case: mean over 12 runs/, /Worst places/]) {
    assert.match(text, want, `assessment report lacks ${want}`);
  }
  assert.doesNotMatch(text, /Run the assessment|Print report|Polar diagram/);
  assert.deepEqual(pageErrors, []);
  await page.close();
});
