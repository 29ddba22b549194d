// Deck plan from the ship geometry, the bottleneck heat map over it, and people as dots.
// Plan view: x forward (bow to the right), y to port (up on screen).

import { el, heat } from './plots.js';

const MARGIN = 3; // m around the hull

const pts = (poly) => poly.map(([x, y]) => `${x},${-y}`).join(' ');
const ring = (poly) => `M${poly.map(([x, y]) => `${x},${-y}`).join('L')}Z`;

/** Density scale: fixed, so runs compare; 3.5 persons/m² is the IMO congestion threshold. */
export const DENSITY_MAX = 4;

export class DeckView {
  constructor(container) {
    this.container = container;
    this.ship = null;
    this.maps = new Map();
    this.mode = 'peak_density';
    this.deck = null;
    this.svg = null;
    this.agentLayer = null;
    this.pool = [];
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
  }

  setBottlenecks(bn) {
    this.maps = new Map((bn?.maps ?? []).map((m) => [m.deck, m]));
  }

  /** The largest value of the current mode over all decks (for the congested-time scale). */
  scaleMax() {
    if (this.mode === 'peak_density') return DENSITY_MAX;
    let m = 0;
    for (const map of this.maps.values()) for (const v of map[this.mode] ?? []) if (v > m) m = v;
    return m || 1;
  }

  show(deckId) {
    this.deck = deckId;
    const ship = this.ship;
    const d = ship?.decks.find((k) => k.id === deckId);
    this.container.replaceChildren();
    if (!d) return;
    const { lo, hi } = this.bbox;
    const vb = [lo[0] - MARGIN, -hi[1] - MARGIN - 2.5, hi[0] - lo[0] + 2 * MARGIN + 6, hi[1] - lo[1] + 2 * MARGIN + 5];
    const svg = el('svg', { viewBox: vb.join(' '), 'data-deck': d.id, preserveAspectRatio: 'xMidYMid meet' });
    svg.append(el('title', {}, `${d.name}: plan view, bow to the right, port side up`));
    // Walkable areas with their holes (even-odd fill).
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
    for (const r of d.handrails ?? []) {
      base.append(el('polyline', { class: 'rail', points: pts(r), fill: 'none' }));
    }
    svg.append(base);

    // Heat map: cells above zero only.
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
          heatLayer.append(el('rect', {
            x, y: -(y + c), width: c, height: c, fill: heat(v / max), 'fill-opacity': 0.85,
          }));
        }
      }
    }
    svg.append(heatLayer);

    const over = el('g');
    for (const e of d.exits ?? []) {
      const [[x1, y1], [x2, y2]] = e.segment;
      over.append(el('line', { class: 'exit', x1, y1: -y1, x2, y2: -y2 }, el('title', {}, e.id)));
    }
    for (const s of ship.stairs ?? []) {
      for (const end of [s.from, s.to]) {
        if (end.deck !== d.id) continue;
        const [[x1, y1], [x2, y2]] = end.segment;
        over.append(el('line', { class: 'stair', x1, y1: -y1, x2, y2: -y2 }, el('title', {}, s.id)));
      }
    }
    svg.append(over);
    // Orientation labels.
    svg.append(el('text', { class: 'bow', x: hi[0] + 1, y: 0.6 }, 'BOW ▶'));
    svg.append(el('text', { class: 'lbl', x: lo[0], y: -hi[1] - 1.2 }, 'PORT'));
    svg.append(el('text', { class: 'lbl', x: lo[0], y: -lo[1] + 2.4 }, 'STARBOARD'));
    svg.append(el('text', { class: 'lbl', x: (lo[0] + hi[0]) / 2, y: -hi[1] - 1.2, 'text-anchor': 'middle' }, d.name));

    this.agentLayer = el('g', { class: 'agents' });
    svg.append(this.agentLayer);
    this.pool = [];
    this.svg = svg;
    this.container.append(svg);
  }

  /** Draw people: [[x, y], ...] on the shown deck. */
  setAgents(list) {
    if (!this.agentLayer) return;
    while (this.pool.length < list.length) {
      const c = el('circle', { class: 'agent', r: 0.38 });
      this.agentLayer.append(c);
      this.pool.push(c);
    }
    for (let i = 0; i < this.pool.length; i++) {
      const c = this.pool[i];
      if (i < list.length) {
        c.setAttribute('cx', list[i][0].toFixed(2));
        c.setAttribute('cy', (-list[i][1]).toFixed(2));
        c.removeAttribute('display');
      } else {
        c.setAttribute('display', 'none');
      }
    }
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
  k.textContent = ' · green: exits and muster stations · blue: stairs';
  container.append(k);
}
