// Deck plan from the ship geometry, the bottleneck heat map over it, and people as dots.
// Plan view: x forward (bow to the right), y to port (up on screen). One deck, or every
// deck stacked (top deck at the top) with the stairs drawn between them and the people on
// them. Pan and zoom: mouse wheel and drag, keyboard (+ − arrows 0), touch pinch.

import { el, heat } from './plots.js';

// Sizes of a 250 m ship's drawing [m]; `DeckView.u` scales them to the ship's length, so
// a small ship (a room, a ferry's one deck) is not drowned in its own labels.
const MARGIN = 3; // around the hull
const LABEL = 5.5; // above each deck in the stacked view, for its name
const GAP = 3; // between stacked decks
const MAX_ZOOM = 24;
/** Below this plan width [px] one deck is drawn folded, aft half above the forward half,
 * at twice the scale: a 190 m ship on a 768 px tablet is otherwise an 80 px strip. */
const FOLD_BELOW_PX = 1000;
let clipSeq = 0;
/** Walking speed assumed on a stair to place people along it [m/s] (the replay keeps
 * only who is on which stair, not how far along: a stair walker is drawn as if walking
 * at this speed from when they stepped on, never past 95 % of the flight). */
const STAIR_SPEED = 0.55;

const pts = (poly) => poly.map(([x, y]) => `${x},${-y}`).join(' ');
const ring = (poly) => `M${poly.map(([x, y]) => `${x},${-y}`).join('L')}Z`;
const mid = (seg) => [(seg[0][0] + seg[1][0]) / 2, (seg[0][1] + seg[1][1]) / 2];

/** Depths drawn on the plan [m]: wet from ankle depth (the report's "wet"), closed from
 * waist depth (nobody walks in it: `crowd::water`). */
const WET_M = 0.08, CLOSED_M = 0.9;

/** The depth plane [a, b, c] of samples [[t, a, b, c]...] at t, linear between them. */
export function planeAt(planes, t) {
  if (!planes?.length) return [0, 0, 0];
  if (t <= planes[0][0]) return planes[0].slice(1);
  const k = planes.findIndex((q) => q[0] > t);
  if (k < 0) return planes.at(-1).slice(1);
  const [ta, ...a] = planes[k - 1], [tb, ...b] = planes[k];
  const u = (t - ta) / (tb - ta || 1);
  return a.map((v, i) => v + u * (b[i] - v));
}

/** The part of polygon `poly` where the depth a + b x + c y is at least `level`
 * (Sutherland–Hodgman against one half-plane). */
export function clipAbove(poly, [a, b, c], level) {
  const f = ([x, y]) => a + b * x + c * y - level;
  const out = [];
  for (let i = 0; i < poly.length; i++) {
    const p = poly[i], q = poly[(i + 1) % poly.length];
    const fp = f(p), fq = f(q);
    if (fp >= 0) out.push(p);
    if ((fp >= 0) !== (fq >= 0)) {
      const u = fp / (fp - fq);
      out.push([p[0] + u * (q[0] - p[0]), p[1] + u * (q[1] - p[1])]);
    }
  }
  return out;
}

/** Density scale: fixed, so runs compare; 3.5 persons/m² is the IMO congestion threshold. */
export const DENSITY_MAX = 4;

/**
 * Who is on a stair in each replay frame. A replay frame lists a person on a stair under
 * the deck they are heading for, held where they stepped on until they step off. So a
 * person is on a stair from the frame their deck changes (to a deck a stair leads to from
 * near where they stood) for as long as they stay exactly there. Returns per frame
 * {t, onDeck: [[deckIdx, x, y]...], onStair: [{stair, up, progress}...]}, progress 0–1
 * along the flight estimated from the time on it (`STAIR_SPEED`).
 */
export function splitFrames(traj, ship) {
  const ids = traj.decks ?? [];
  const stairs = (ship?.stairs ?? []).map((s) => {
    const a = mid(s.from.segment), b = mid(s.to.segment);
    return { from: ids.indexOf(s.from.deck), to: ids.indexOf(s.to.deck), a, b,
      len: Math.hypot(s.run ?? Math.hypot(b[0] - a[0], b[1] - a[1]), s.rise ?? 0) || 1 };
  });
  /** The stair from deck `d0` to `d1` with its end on d0 nearest (x, y), within 3 m. */
  const which = (d0, d1, x, y) => {
    let best = -1, bd = 3;
    stairs.forEach((s, i) => {
      const end = s.from === d0 && s.to === d1 ? s.a : s.to === d0 && s.from === d1 ? s.b : null;
      if (!end) return;
      const d = Math.hypot(end[0] - x, end[1] - y);
      if (d < bd) { bd = d; best = i; }
    });
    return best;
  };
  const prev = new Map(); // agent → {deck, x, y, stair, since}
  return (traj.frames ?? []).map((fr) => {
    const onDeck = [], onStair = [];
    for (const [id, deck, x, y] of fr.agents) {
      const p = prev.get(id);
      let stair = -1, since = fr.t;
      if (p && p.deck !== deck) {
        stair = which(p.deck, deck, p.x, p.y);
        if (stair < 0) stair = which(p.deck, deck, x, y);
      } else if (p && p.stair >= 0 && p.x === x && p.y === y) {
        stair = p.stair; since = p.since;
      }
      prev.set(id, { deck, x, y, stair, since });
      if (stair < 0) { onDeck.push([deck, x, y]); continue; }
      const s = stairs[stair];
      onStair.push({ stair, up: deck === s.to, progress: Math.min(0.95, ((fr.t - since + 0.5 * (traj.dt_s || 1)) * STAIR_SPEED) / s.len) });
    }
    return { t: fr.t, onDeck, onStair };
  });
}

export class DeckView {
  constructor(container) {
    this.container = container;
    this.ship = null;
    this.maps = new Map();
    this.mode = 'peak_density';
    this.layout = 'one';
    this.deck = null;
    this.svg = null;
    this.agentLayer = null;
    this.stairLayer = null;
    this.pool = [];
    this.stairPool = [];
    this.offsets = new Map(); // deck id → y offset in the stacked view
    this.vb0 = null;
    this.vb = null;
    this.deckOrder = [];
    this.folded = false;
    this.bindGestures();
    // Redraw when the plan crosses the fold width (a tablet turned, a window resized).
    new ResizeObserver(() => {
      if (this.svg && this.layout === 'one' && this.wantsFold() !== this.folded) this.show(this.deck);
    }).observe(container);
  }

  wantsFold() {
    const w = this.container.clientWidth;
    return w > 0 && w < FOLD_BELOW_PX;
  }

  setShip(ship) {
    this.ship = ship;
    let lo = [Infinity, Infinity], hi = [-Infinity, -Infinity];
    for (const d of ship.decks) {
      for (const a of d.walkable) {
        for (const [x, y] of a.outer) {
          lo = [Math.min(lo[0], x), Math.min(lo[1], y)];
          hi = [Math.max(hi[0], x), Math.max(hi[1], y)];
        }
      }
    }
    this.bbox = { lo, hi };
    this.u = Math.min(1, Math.max((hi[0] - lo[0]) / 250, (hi[1] - lo[1]) / 40, 0.02));
    // Top deck first in the stacked view.
    this.deckOrder = [...ship.decks].sort((a, b) => (b.z ?? 0) - (a.z ?? 0));
    const band = hi[1] - lo[1] + (LABEL + GAP) * this.u;
    this.offsets = new Map(this.deckOrder.map((d, k) => [d.id, k * band + LABEL * this.u + hi[1]]));
  }

  setBottlenecks(bn) {
    this.maps = new Map((bn?.maps ?? []).map((m) => [m.deck, m]));
  }

  /** The water on the decks over time (the report's `damage.water`), drawn at `setWaterTime`. */
  setWater(water) {
    this.water = water ?? [];
    this.waterT = null;
  }

  /** Draw the water as it stands at time t [s]. */
  setWaterTime(t) {
    this.waterT = t;
    this.drawWater();
  }

  drawWater() {
    if (!this.svg) return;
    for (const g of this.svg.querySelectorAll('g.water')) {
      g.replaceChildren();
      if (this.waterT == null) continue;
      for (const w of this.water ?? []) {
        if (w.deck !== g.dataset.deck) continue;
        const p = planeAt(w.planes, this.waterT);
        const [x0, x1] = w.x_m, [y0, y1] = w.y_m;
        const rect = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
        for (const [level, cls] of [[WET_M, 'water-wet'], [CLOSED_M, 'water-closed']]) {
          const poly = clipAbove(rect, p, level);
          if (poly.length > 2) {
            g.append(el('polygon', { class: cls, points: pts(poly) },
              el('title', {}, `${w.compartment}: ${cls === 'water-closed' ? 'water 0.9 m deep or more, closed' : 'water 8 cm deep or more'}`)));
          }
        }
      }
    }
  }

  /** The largest value of the current mode over all decks (for the congested-time scale). */
  scaleMax() {
    if (this.mode === 'peak_density') return DENSITY_MAX;
    let m = 0;
    for (const map of this.maps.values()) for (const v of map[this.mode] ?? []) if (v > m) m = v;
    return m || 1;
  }

  /** Screen y offset of a deck: 0 for the one-deck view. */
  off(deckId) {
    return this.layout === 'all' ? (this.offsets.get(deckId) ?? 0) : 0;
  }

  /** One deck's geometry and heat map, in a group shifted by the deck's offset. */
  deckGroup(d) {
    const { lo, hi } = this.bbox;
    const g = el('g', { class: 'deck', 'data-deck': d.id, transform: `translate(0 ${this.off(d.id)})` });
    const base = el('g', { class: 'geom' });
    for (const a of d.walkable) {
      const dd = [ring(a.outer), ...(a.holes ?? []).map(ring)].join('');
      base.append(el('path', { class: 'walk', d: dd, 'fill-rule': 'evenodd' }));
    }
    for (const p of d.pois ?? []) {
      base.append(el('polygon', { class: p.kind === 'muster' ? 'poi-muster' : 'poi-other', points: pts(p.polygon) },
        el('title', {}, `${p.id} (${p.kind})`)));
    }
    for (const o of d.obstacles ?? []) base.append(el('polygon', { class: 'obst', points: pts(o) }));
    for (const r of d.handrails ?? []) base.append(el('polyline', { class: 'rail', points: pts(r), fill: 'none' }));
    g.append(base);
    // The water on this deck (a damage case): over the whole floor of each compartment,
    // casings and cabins included, as the flooding has it.
    g.append(el('g', { class: 'water', 'data-deck': d.id }));

    const map = this.maps.get(d.id);
    const heatLayer = el('g', { class: 'heat', 'data-mode': this.mode });
    if (map) {
      const vals = map[this.mode] ?? [];
      const max = this.scaleMax();
      const c = map.cell_m;
      for (let iy = 0; iy < map.ny; iy++) {
        for (let ix = 0; ix < map.nx; ix++) {
          const v = vals[iy * map.nx + ix];
          if (!(v > 0.02 * max)) continue;
          const x = map.origin[0] + ix * c, y = map.origin[1] + iy * c;
          heatLayer.append(el('rect', { x, y: -(y + c), width: c, height: c, fill: heat(v / max), 'fill-opacity': 0.85 }));
        }
      }
    }
    g.append(heatLayer);
    const over = el('g');
    for (const e of d.exits ?? []) {
      const [[x1, y1], [x2, y2]] = e.segment;
      over.append(el('line', { class: 'exit', x1, y1: -y1, x2, y2: -y2 }, el('title', {}, e.id)));
    }
    for (const s of this.ship.stairs ?? []) {
      for (const end of [s.from, s.to]) {
        if (end.deck !== d.id) continue;
        const [[x1, y1], [x2, y2]] = end.segment;
        over.append(el('line', { class: 'stair', x1, y1: -y1, x2, y2: -y2 }, el('title', {}, s.id)));
      }
    }
    g.append(over);
    if (this.layout === 'all') {
      g.append(el('text', { class: 'deck-name', x: lo[0], y: -hi[1] - 1.2 * this.u, 'font-size': 3.4 * this.u }, d.name));
    }
    return g;
  }

  /** Draw the chosen deck (one-deck view) or every deck stacked. Keeps the zoom. */
  show(deckId) {
    this.deck = deckId;
    const ship = this.ship;
    const keep = this.svg && this.vb && this.vb0 && this.lastLayout === this.layout ? this.zoomState() : null;
    this.container.replaceChildren();
    this.stairLayer = el('g', { class: 'stair-agents' });
    this.agentLayer = el('g', { class: 'agents' });
    this.mirror = null; // the folded plan's second copy of the people layers
    this.folded = false;
    if (!ship) return;
    const { lo, hi } = this.bbox;
    const u = this.u, M = MARGIN * u;
    const w = hi[0] - lo[0] + 2 * M + 6 * u;
    let vb, svg;
    if (this.layout === 'all') {
      const n = this.deckOrder.length;
      const band = hi[1] - lo[1] + (LABEL + GAP) * u;
      vb = [lo[0] - M, -M, w, n * band + 2 * M - GAP * u];
      svg = el('svg', { viewBox: vb.join(' '), 'data-layout': 'all', preserveAspectRatio: 'xMidYMid meet' });
      svg.append(el('title', {}, `All ${n} decks, top deck first: plan views, bow to the right, port side up; stairs between decks`));
      // Stairs first, under the decks' outlines: a line from the lower end to the upper.
      const links = el('g', { class: 'stair-links' });
      for (const s of ship.stairs ?? []) {
        const [fx, fy] = mid(s.from.segment), [tx, ty] = mid(s.to.segment);
        links.append(el('line', { class: 'stair-link', x1: fx, y1: -fy + this.off(s.from.deck), x2: tx, y2: -ty + this.off(s.to.deck) },
          el('title', {}, `${s.id}: ${s.from.deck} → ${s.to.deck}`)));
      }
      for (const d of this.deckOrder) svg.append(this.deckGroup(d));
      svg.append(links);
      svg.append(el('text', { class: 'bow', x: hi[0] + u, y: this.off(this.deckOrder[0]?.id) + 0.6 * u, 'font-size': 1.8 * u }, 'BOW ▶'));
    } else {
      const d = ship.decks.find((k) => k.id === deckId);
      if (!d) return;
      const fs = 1.6 * u;
      this.folded = this.wantsFold();
      if (this.folded) {
        // Folded: the deck drawn twice, each copy clipped to one half, the forward half
        // moved under the aft one, both at double scale. (Not <use>: the page's styles do
        // not reach into a <use> copy.) The forward copy has its own people layers.
        const split = (lo[0] + hi[0]) / 2, half = split - lo[0];
        const top = -hi[1] - M - 2.5 * u, h = hi[1] - lo[1] + 2 * M + 3 * u;
        const id = `deck-fold-${++clipSeq}`;
        const clip = (cid, x0, x1) => el('clipPath', { id: cid }, el('rect', { x: x0, y: top, width: x1 - x0, height: h }));
        const defs = el('defs', {}, clip(`${id}-aft`, lo[0] - M, split + M), clip(`${id}-fwd`, split - M, hi[0] + 6 * u));
        this.mirror = { agentLayer: el('g', { class: 'agents' }), stairLayer: el('g', { class: 'stair-agents' }), pool: [], stairPool: [] };
        const aft = el('g', { 'clip-path': `url(#${id}-aft)` }, this.deckGroup(d), this.agentLayer, this.stairLayer);
        const fwd = el('g', { transform: `translate(${-half},${h})` },
          el('g', { 'clip-path': `url(#${id}-fwd)` }, this.deckGroup(d), this.mirror.agentLayer, this.mirror.stairLayer));
        vb = [lo[0] - M, top, half + 2 * M + 6 * u, 2 * h];
        svg = el('svg', { viewBox: vb.join(' '), 'data-deck': d.id, 'data-layout': 'one', 'data-folded': 'true', preserveAspectRatio: 'xMidYMid meet' });
        svg.append(el('title', {}, `${d.name}: plan view folded in two, aft half above, forward half below, bow to the right, port side up`));
        svg.append(defs, aft, fwd);
        svg.append(el('text', { class: 'lbl', x: lo[0], y: -hi[1] - 1.2 * u, 'font-size': fs }, `${d.name}: aft half ▸ continues below`));
        svg.append(el('text', { class: 'lbl', x: lo[0], y: -hi[1] - 1.2 * u + h, 'font-size': fs }, 'forward half'));
        svg.append(el('text', { class: 'bow', x: hi[0] - half + u, y: h + 0.6 * u, 'font-size': 1.8 * u }, 'BOW ▶'));
      } else {
        vb = [lo[0] - M, -hi[1] - M - 2.5 * u, w, hi[1] - lo[1] + 2 * M + 5 * u];
        svg = el('svg', { viewBox: vb.join(' '), 'data-deck': d.id, 'data-layout': 'one', preserveAspectRatio: 'xMidYMid meet' });
        svg.append(el('title', {}, `${d.name}: plan view, bow to the right, port side up`));
        svg.append(this.deckGroup(d));
        svg.append(el('text', { class: 'bow', x: hi[0] + u, y: 0.6 * u, 'font-size': 1.8 * u }, 'BOW ▶'));
        svg.append(el('text', { class: 'lbl', x: lo[0], y: -hi[1] - 1.2 * u, 'font-size': fs }, 'PORT'));
        svg.append(el('text', { class: 'lbl', x: lo[0], y: -lo[1] + 2.4 * u, 'font-size': fs }, 'STARBOARD'));
        svg.append(el('text', { class: 'lbl', x: (lo[0] + hi[0]) / 2, y: -hi[1] - 1.2 * u, 'text-anchor': 'middle', 'font-size': fs }, d.name));
        svg.append(this.agentLayer, this.stairLayer);
      }
    }
    if (this.layout === 'all') svg.append(this.agentLayer, this.stairLayer);
    this.pool = [];
    this.stairPool = [];
    this.svg = svg;
    this.vb0 = vb;
    this.vb = [...vb];
    this.lastLayout = this.layout;
    this.container.append(svg);
    this.drawWater();
    if (keep) this.restoreZoom(keep);
    else this.applyView();
  }

  /** Draw one split replay frame (`splitFrames`); returns {deck, stairs, total}. */
  setFrame(f, deckIndexToId) {
    if (!this.agentLayer || !f) return { deck: 0, stairs: 0, total: 0 };
    const all = this.layout === 'all';
    const here = [];
    for (const [di, x, y] of f.onDeck) {
      const id = deckIndexToId[di];
      if (all) here.push([x, -y + this.off(id)]);
      else if (id === this.deck) here.push([x, -y]);
    }
    this.place(this.agentLayer, this.pool, here, 'agent', all ? 0.75 : 0.38);
    if (this.mirror) this.place(this.mirror.agentLayer, this.mirror.pool, here, 'agent', 0.38);
    const stairs = [];
    for (const s of f.onStair) {
      const st = this.ship.stairs?.[s.stair];
      if (!st) continue;
      const [fx, fy] = mid(st.from.segment), [tx, ty] = mid(st.to.segment);
      if (all) {
        const a = [fx, -fy + this.off(st.from.deck)], b = [tx, -ty + this.off(st.to.deck)];
        const u = s.up ? s.progress : 1 - s.progress;
        stairs.push([a[0] + (b[0] - a[0]) * u, a[1] + (b[1] - a[1]) * u]);
      } else if (st.from.deck === this.deck || st.to.deck === this.deck) {
        // One deck: at the stair's end on this deck, the way they are going.
        const [x, y] = st.from.deck === this.deck ? [fx, fy] : [tx, ty];
        stairs.push([x + 0.5 * (stairs.length % 3), -y - 0.5 * (Math.floor(stairs.length / 3) % 3)]);
      }
    }
    this.place(this.stairLayer, this.stairPool, stairs, 'agent on-stair', all ? 0.95 : 0.5);
    if (this.mirror) this.place(this.mirror.stairLayer, this.mirror.stairPool, stairs, 'agent on-stair', 0.5);
    return { deck: here.length, stairs: stairs.length, total: f.onDeck.length + f.onStair.length };
  }

  place(layer, pool, list, cls, r) {
    while (pool.length < list.length) {
      const c = el('circle', { class: cls, r });
      layer.append(c);
      pool.push(c);
    }
    for (const c of pool) c.setAttribute('r', r);
    for (let i = 0; i < pool.length; i++) {
      const c = pool[i];
      if (i < list.length) {
        c.setAttribute('cx', list[i][0].toFixed(2));
        c.setAttribute('cy', list[i][1].toFixed(2));
        c.removeAttribute('display');
      } else {
        c.setAttribute('display', 'none');
      }
    }
  }

  /** Draw people: [[x, y], ...] on the shown deck (one-deck view). */
  setAgents(list) {
    const here = list.map(([x, y]) => [x, -y]);
    if (this.agentLayer) this.place(this.agentLayer, this.pool, here, 'agent', 0.38);
    if (this.mirror) this.place(this.mirror.agentLayer, this.mirror.pool, here, 'agent', 0.38);
  }

  // ---------------------------------------------------------------- pan and zoom

  zoom() { return this.vb0 ? this.vb0[2] / this.vb[2] : 1; }

  zoomState() {
    const [x, y, w, h] = this.vb;
    return { z: this.zoom(), cx: (x + w / 2 - this.vb0[0]) / this.vb0[2], cy: (y + h / 2 - this.vb0[1]) / this.vb0[3] };
  }

  restoreZoom(s) {
    const [x0, y0, w0, h0] = this.vb0;
    const w = w0 / s.z, h = h0 / s.z;
    this.vb = [x0 + s.cx * w0 - w / 2, y0 + s.cy * h0 - h / 2, w, h];
    this.applyView();
  }

  applyView() {
    if (!this.svg || !this.vb0) return;
    const [x0, y0, w0, h0] = this.vb0;
    let [x, y, w, h] = this.vb;
    const z = Math.min(MAX_ZOOM, Math.max(1, w0 / w));
    w = w0 / z; h = h0 / z;
    // Keep the view over the plan.
    x = Math.min(Math.max(x, x0), x0 + w0 - w);
    y = Math.min(Math.max(y, y0), y0 + h0 - h);
    this.vb = [x, y, w, h];
    this.svg.setAttribute('viewBox', this.vb.map((v) => +v.toFixed(3)).join(' '));
    this.container.dataset.zoom = z.toFixed(2);
    this.onView?.(z);
  }

  /** Zoom by `f` about the point (ux, uy) in plan coordinates (default: the centre). */
  zoomBy(f, ux, uy) {
    if (!this.vb) return;
    const [x, y, w, h] = this.vb;
    const cx = ux ?? x + w / 2, cy = uy ?? y + h / 2;
    const z = Math.min(MAX_ZOOM, Math.max(1, this.zoom() * f));
    const k = this.vb0[2] / z / w;
    this.vb = [cx - (cx - x) * k, cy - (cy - y) * k, w * k, h * k];
    this.applyView();
  }

  /** Pan by a share of the view (keyboard) or by plan units. */
  panBy(dx, dy) {
    if (!this.vb) return;
    this.vb[0] += dx; this.vb[1] += dy;
    this.applyView();
  }

  resetView() {
    if (!this.vb0) return;
    this.vb = [...this.vb0];
    this.applyView();
  }

  /** Client (screen) point → plan coordinates, and client pixels → plan units. */
  toUser(cx, cy) {
    const m = this.svg?.getScreenCTM();
    if (!m) return null;
    const p = new DOMPoint(cx, cy).matrixTransform(m.inverse());
    return [p.x, p.y, 1 / m.a];
  }

  bindGestures() {
    const c = this.container;
    const pointers = new Map();
    let pinch = null;
    c.addEventListener('wheel', (ev) => {
      if (!this.svg) return;
      ev.preventDefault();
      const u = this.toUser(ev.clientX, ev.clientY);
      const f = Math.exp(-Math.max(-200, Math.min(200, ev.deltaY)) * 0.002);
      this.zoomBy(f, u?.[0], u?.[1]);
    }, { passive: false });
    c.addEventListener('pointerdown', (ev) => {
      if (!this.svg || (ev.pointerType === 'mouse' && ev.button !== 0)) return;
      try { c.setPointerCapture(ev.pointerId); } catch { /* synthetic or gone pointer */ }
      pointers.set(ev.pointerId, [ev.clientX, ev.clientY]);
      pinch = null;
      c.classList.add('dragging');
    });
    const end = (ev) => {
      pointers.delete(ev.pointerId);
      pinch = null;
      if (!pointers.size) c.classList.remove('dragging');
    };
    c.addEventListener('pointerup', end);
    c.addEventListener('pointercancel', end);
    c.addEventListener('pointermove', (ev) => {
      if (!pointers.has(ev.pointerId) || !this.svg) return;
      const prev = pointers.get(ev.pointerId);
      pointers.set(ev.pointerId, [ev.clientX, ev.clientY]);
      if (pointers.size === 1) {
        const u = this.toUser(0, 0);
        const s = u ? u[2] : 1;
        this.panBy(-(ev.clientX - prev[0]) * s, -(ev.clientY - prev[1]) * s);
      } else if (pointers.size === 2) {
        const [a, b] = [...pointers.values()];
        const d = Math.hypot(a[0] - b[0], a[1] - b[1]);
        const mx = (a[0] + b[0]) / 2, my = (a[1] + b[1]) / 2;
        if (pinch && pinch.d > 0) {
          const u = this.toUser(mx, my);
          this.zoomBy(d / pinch.d, u?.[0], u?.[1]);
          const s = this.toUser(0, 0)?.[2] ?? 1;
          this.panBy(-(mx - pinch.mx) * s, -(my - pinch.my) * s);
        }
        pinch = { d, mx, my };
      }
    });
    c.addEventListener('keydown', (ev) => {
      if (!this.vb) return;
      const step = 0.1;
      const [, , w, h] = this.vb;
      const k = ev.key;
      if (k === '+' || k === '=') this.zoomBy(1.25);
      else if (k === '-' || k === '_') this.zoomBy(0.8);
      else if (k === '0' || k === 'Home') this.resetView();
      else if (k === 'ArrowLeft') this.panBy(-step * w, 0);
      else if (k === 'ArrowRight') this.panBy(step * w, 0);
      else if (k === 'ArrowUp') this.panBy(0, -step * h);
      else if (k === 'ArrowDown') this.panBy(0, step * h);
      else return;
      ev.preventDefault();
    });
  }
}

/** Legend element for the current mode. */
export function legend(container, mode, max) {
  container.replaceChildren();
  const steps = 5;
  const label = document.createElement('span');
  label.textContent = mode === 'peak_density' ? 'Peak density, persons/m²:' : 'Time congested, s:';
  container.append(label);
  for (let i = 0; i <= steps; i++) {
    const v = (max * i) / steps;
    const sw = document.createElement('span');
    sw.className = 'sw';
    sw.style.background = heat(v / max);
    const t = document.createElement('span');
    t.textContent = mode === 'peak_density' ? v.toFixed(1) + (i === steps ? '+' : '') : Math.round(v).toString();
    container.append(sw, t);
  }
  const k = document.createElement('span');
  k.className = 'muted';
  k.textContent = ' · green: exits and muster stations · blue: stairs · ringed dots: people on a stair';
  container.append(k);
}
