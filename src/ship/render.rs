//! Deck plans as SVG, for a ship's officer: walls, obstacles, cabins, public spaces,
//! muster stations, lifts, stairs, exits, handrails and main vertical zones, with a
//! legend, the deck's name and height, a scale bar and frame positions in metres; with
//! `routes`, the quadtree cells coloured by distance to safety and the route graph.
//! Pure: returns the document as a `String`.

use std::fmt::Write;

use crate::geometry::{Aabb, Segment, Vec2};
use crate::ship::deck_map::DeckMap;
use crate::ship::layout::{Deck, PoiKind, Ship};
use crate::ship::routes::{GridParams, Routes};
use crate::ship::validate::is_free;

/// What to draw.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Indices of the decks to draw, drawn from the highest down; `None` = all.
    pub decks: Option<Vec<usize>>,
    /// Draw quadtree cells (coloured by cost to safety) and the route graph.
    pub routes: bool,
    /// Drawing scale [px per m].
    pub px_per_m: f64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            decks: None,
            routes: false,
            px_per_m: 7.0,
        }
    }
}

const MARGIN: f64 = 30.0;
const TITLE_H: f64 = 26.0;
const AXIS_H: f64 = 62.0;
const LEGEND_H: f64 = 58.0;

const C_SEA: &str = "#e4eaf1";
const C_FLOOR: &str = "#ffffff";
const C_CABIN: &str = "#cfe2f6";
const C_PUBLIC: &str = "#fde9a9";
const C_MUSTER: &str = "#9fdc9f";
const C_LIFT: &str = "#b5b5b5";
const C_OBSTACLE: &str = "#6b5a4a";
const C_WALL: &str = "#1b1b1b";
const C_RAIL: &str = "#e07b00";
const C_EXIT: &str = "#0a9a2a";
const C_STAIR: &str = "#7b2fbe";
const C_ZONE: &str = "#d0021b";
const C_EDGE: &str = "#2f5fb3";

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Plane → page transform of one panel.
struct Frame {
    x0: f64,
    y_top: f64,
    top: f64,
    s: f64,
}

impl Frame {
    fn p(&self, v: Vec2) -> (f64, f64) {
        (
            MARGIN + (v.x - self.x0) * self.s,
            self.top + (self.y_top - v.y) * self.s,
        )
    }
    fn path(&self, ring: &[Vec2]) -> String {
        let mut d = String::new();
        for (i, &v) in ring.iter().enumerate() {
            let (x, y) = self.p(v);
            let _ = write!(d, "{}{x:.1},{y:.1}", if i == 0 { "M" } else { "L" });
        }
        d.push('Z');
        d
    }
    fn line(&self, out: &mut String, s: &Segment, style: &str) {
        let (x1, y1) = self.p(s.a);
        let (x2, y2) = self.p(s.b);
        let _ = writeln!(
            out,
            r#"<line x1="{x1:.1}" y1="{y1:.1}" x2="{x2:.1}" y2="{y2:.1}" {style}/>"#
        );
    }
}

/// Colour for a cost in [0, 1]: green, yellow, red.
fn ramp(u: f64) -> String {
    let u = u.clamp(0.0, 1.0);
    let (r, g) = if u < 0.5 {
        (2.0 * u, 1.0)
    } else {
        (1.0, 2.0 * (1.0 - u))
    };
    format!(
        "#{:02x}{:02x}40",
        (60.0 + 195.0 * r) as u8,
        (60.0 + 160.0 * g) as u8
    )
}

/// The deck plan(s) of `ship` as an SVG document.
pub fn render(ship: &Ship, opts: &RenderOptions) -> String {
    let mut which: Vec<usize> = opts
        .decks
        .clone()
        .unwrap_or_else(|| (0..ship.decks.len()).collect());
    which.retain(|&d| d < ship.decks.len());
    // Highest deck on top, as on a general arrangement plan.
    which.sort_by(|&a, &b| ship.decks[b].z.total_cmp(&ship.decks[a].z));
    let routes = opts
        .routes
        .then(|| Routes::build(ship, GridParams::default(), &[None]));
    let s = opts.px_per_m;
    let mut all = Aabb::empty();
    for &d in &which {
        let b = ship.decks[d].walkable_bounds();
        all.include(b.min);
        all.include(b.max);
    }
    if !all.min.is_finite() {
        all = Aabb {
            min: Vec2::ZERO,
            max: Vec2::new(1.0, 1.0),
        };
    }
    let width = all.width() * s + 2.0 * MARGIN;
    let panel_h = |d: &Deck| d.walkable_bounds().height() * s + TITLE_H + AXIS_H;
    let height: f64 = LEGEND_H
        + which
            .iter()
            .map(|&d| panel_h(&ship.decks[d]) + 16.0)
            .sum::<f64>()
        + MARGIN;
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.0} {height:.0}" font-family="DejaVu Sans, Arial, sans-serif">"#
    );
    let _ = writeln!(
        out,
        r#"<rect x="0" y="0" width="{width:.0}" height="{height:.0}" fill="white"/>"#
    );
    legend(&mut out, ship, opts.routes);
    let mut top = LEGEND_H;
    for &d in &which {
        let deck = &ship.decks[d];
        let b = deck.walkable_bounds();
        let f = Frame {
            x0: all.min.x,
            y_top: b.max.y,
            top: top + TITLE_H,
            s,
        };
        deck_panel(&mut out, ship, d, &f, &b, routes.as_ref());
        top += panel_h(deck) + 16.0;
    }
    out.push_str("</svg>\n");
    out
}

fn legend(out: &mut String, ship: &Ship, routes: bool) {
    let _ = writeln!(
        out,
        r#"<text x="{MARGIN}" y="20" font-size="15" font-weight="bold">{} — deck plans (x forward →, port up; metres from midships)</text>"#,
        esc(&ship.name)
    );
    let mut items: Vec<(String, &str)> = vec![
        (
            format!(
                r#"<rect width="16" height="10" fill="{C_CABIN}" stroke="{C_WALL}" stroke-width="0.5"/>"#
            ),
            "cabin",
        ),
        (
            format!(
                r#"<rect width="16" height="10" fill="{C_PUBLIC}" stroke="{C_WALL}" stroke-width="0.5"/>"#
            ),
            "public space",
        ),
        (
            format!(
                r#"<rect width="16" height="10" fill="{C_MUSTER}" fill-opacity="0.6" stroke="{C_EXIT}" stroke-dasharray="2,1"/>"#
            ),
            "muster station",
        ),
        (
            format!(
                r#"<rect width="16" height="10" fill="{C_LIFT}"/><path d="M0,0L16,10M16,0L0,10" stroke="white"/>"#
            ),
            "lift (not for evacuation)",
        ),
        (
            format!(r#"<rect width="16" height="10" fill="{C_OBSTACLE}"/>"#),
            "furniture / obstacle",
        ),
        (
            format!(r#"<line x1="0" y1="5" x2="16" y2="5" stroke="{C_WALL}" stroke-width="1.6"/>"#),
            "wall",
        ),
        (
            format!(r#"<line x1="0" y1="5" x2="16" y2="5" stroke="{C_EXIT}" stroke-width="5"/>"#),
            "exit to safety",
        ),
        (
            format!(r#"<line x1="0" y1="5" x2="16" y2="5" stroke="{C_STAIR}" stroke-width="5"/>"#),
            "stair (▲ up / ▼ down)",
        ),
        (
            format!(
                r#"<line x1="0" y1="5" x2="16" y2="5" stroke="{C_RAIL}" stroke-width="1.5" stroke-dasharray="3,2"/>"#
            ),
            "handrail",
        ),
        (
            format!(
                r#"<line x1="8" y1="0" x2="8" y2="10" stroke="{C_ZONE}" stroke-width="1.5" stroke-dasharray="5,3"/>"#
            ),
            "main vertical zone bulkhead",
        ),
    ];
    if routes {
        items.push((
            format!(
                r#"<rect width="5" height="10" fill="{}"/><rect x="5" width="6" height="10" fill="{}"/><rect x="11" width="5" height="10" fill="{}"/>"#,
                ramp(0.0),
                ramp(0.5),
                ramp(1.0)
            ),
            "route cell: near → far from safety",
        ));
        items.push((
            format!(r#"<line x1="0" y1="5" x2="16" y2="5" stroke="{C_EDGE}" stroke-width="1"/>"#),
            "route graph edge",
        ));
    }
    let mut x = MARGIN;
    let mut y = 32.0;
    for (sym, label) in items {
        let w = 24.0 + 6.2 * label.chars().count() as f64 + 14.0;
        if x + w > 1500.0 {
            x = MARGIN;
            y += 16.0;
        }
        let _ = writeln!(
            out,
            r#"<g transform="translate({x:.0},{y:.0})">{sym}<text x="21" y="9.5" font-size="11">{label}</text></g>"#
        );
        x += w;
    }
}

fn deck_panel(
    out: &mut String,
    ship: &Ship,
    d: usize,
    f: &Frame,
    b: &Aabb,
    routes: Option<&Routes>,
) {
    let deck = &ship.decks[d];
    let (s, top) = (f.s, f.top);
    let map = DeckMap::new(ship, d);
    let _ = writeln!(
        out,
        r##"<g id="deck-{}"><text x="{MARGIN}" y="{:.1}" font-size="14" font-weight="bold">{}</text><text x="{:.1}" y="{:.1}" font-size="12" fill="#444" text-anchor="end">id {} · z = {:.2} m above the centre of rotation · {} exits · {} cabins, {} berths</text>"##,
        esc(&deck.id),
        top - 8.0,
        esc(if deck.name.is_empty() {
            &deck.id
        } else {
            &deck.name
        }),
        MARGIN + (b.max.x - f.x0) * s,
        top - 8.0,
        esc(&deck.id),
        deck.z,
        deck.exits.len(),
        deck.pois
            .iter()
            .filter(|p| p.kind == PoiKind::Cabin)
            .count(),
        deck.pois
            .iter()
            .filter(|p| p.kind == PoiKind::Cabin)
            .map(|p| u64::from(p.berths))
            .sum::<u64>(),
    );
    // Background: what is not walkable.
    let (bx, by) = f.p(Vec2::new(f.x0, b.max.y));
    let _ = writeln!(
        out,
        r#"<rect x="{bx:.1}" y="{by:.1}" width="{:.1}" height="{:.1}" fill="{C_SEA}"/>"#,
        (b.max.x - f.x0) * s,
        b.height() * s
    );
    for a in &deck.walkable {
        let mut dpath = f.path(&a.outer);
        for h in &a.holes {
            dpath.push_str(&f.path(h));
        }
        let _ = writeln!(
            out,
            r#"<path d="{dpath}" fill="{C_FLOOR}" fill-rule="evenodd"/>"#
        );
    }
    for poi in &deck.pois {
        let style = match poi.kind {
            PoiKind::Cabin => format!(r#"fill="{C_CABIN}""#),
            PoiKind::Public => format!(r#"fill="{C_PUBLIC}""#),
            PoiKind::Muster => continue,
            PoiKind::Lift => format!(r#"fill="{C_LIFT}""#),
        };
        let _ = writeln!(out, r#"<path d="{}" {style}/>"#, f.path(&poi.polygon));
    }
    if let Some(r) = routes {
        route_layer(out, r, d, f);
    }
    for poi in deck.pois.iter().filter(|p| p.kind == PoiKind::Muster) {
        let _ = writeln!(
            out,
            r#"<path d="{}" fill="{C_MUSTER}" fill-opacity="0.45" stroke="{C_EXIT}" stroke-width="0.8" stroke-dasharray="3,2"/>"#,
            f.path(&poi.polygon)
        );
    }
    for ob in &deck.obstacles {
        let _ = writeln!(out, r#"<path d="{}" fill="{C_OBSTACLE}"/>"#, f.path(ob));
    }
    for poi in deck.pois.iter().filter(|p| p.kind == PoiKind::Lift) {
        let bb = Aabb::of_points(&poi.polygon);
        let (x1, y1) = f.p(Vec2::new(bb.min.x, bb.max.y));
        let (x2, y2) = f.p(Vec2::new(bb.max.x, bb.min.y));
        let _ = writeln!(
            out,
            r#"<path d="M{x1:.1},{y1:.1}L{x2:.1},{y2:.1}M{x2:.1},{y1:.1}L{x1:.1},{y2:.1}" stroke="white" stroke-width="1"/>"#
        );
    }
    for w in &map.walls {
        f.line(
            out,
            &w.seg,
            &format!(r#"stroke="{C_WALL}" stroke-width="1.3" stroke-linecap="square""#),
        );
    }
    for rail in &deck.handrails {
        let mut dpath = String::new();
        for (i, &v) in rail.iter().enumerate() {
            let (x, y) = f.p(v);
            let _ = write!(dpath, "{}{x:.1},{y:.1}", if i == 0 { "M" } else { "L" });
        }
        let _ = writeln!(
            out,
            r#"<path d="{dpath}" fill="none" stroke="{C_RAIL}" stroke-width="1.4" stroke-dasharray="3,2"/>"#
        );
    }
    for e in &deck.exits {
        f.line(
            out,
            &e.segment,
            &format!(r#"stroke="{C_EXIT}" stroke-width="5""#),
        );
        let n = outward(deck, &e.segment);
        let (x, y) = f.p(e.segment.midpoint() + n * (9.0 / s));
        let _ = writeln!(
            out,
            r#"<text x="{x:.1}" y="{:.1}" font-size="9" font-weight="bold" fill="{C_EXIT}" text-anchor="middle">EXIT</text>"#,
            y + 3.0
        );
    }
    for st in &ship.stairs {
        for (end, up, other) in [(&st.from, true, &st.to), (&st.to, false, &st.from)] {
            if end.deck != deck.id {
                continue;
            }
            f.line(
                out,
                &end.segment,
                &format!(r#"stroke="{C_STAIR}" stroke-width="5""#),
            );
            let n = outward(deck, &end.segment);
            let c = end.segment.midpoint();
            let (tx, ty) = f.p(c + n * (1.0 + 6.0 / s));
            let _ = writeln!(
                out,
                r#"<text x="{tx:.1}" y="{:.1}" font-size="10" font-weight="bold" fill="{C_STAIR}" text-anchor="middle">{}{}</text>"#,
                ty + 3.5,
                if up { "▲" } else { "▼" },
                esc(&other.deck)
            );
        }
    }
    // Room names where they fit.
    for poi in deck.pois.iter().filter(|p| p.kind == PoiKind::Public) {
        let bb = Aabb::of_points(&poi.polygon);
        let label = room_label(&poi.id);
        let w = 5.6 * label.chars().count() as f64;
        if bb.width() * s > w + 4.0 && bb.height() * s > 14.0 {
            let (x, y) = f.p(Vec2::new(
                (bb.min.x + bb.max.x) * 0.5,
                (bb.min.y + bb.max.y) * 0.5,
            ));
            let _ = writeln!(
                out,
                r##"<text x="{x:.1}" y="{:.1}" font-size="10" text-anchor="middle" fill="#5a4300" stroke="white" stroke-width="2.5" paint-order="stroke">{}</text>"##,
                y + 3.5,
                esc(&label)
            );
        }
    }
    let bottom = top + b.height() * s;
    for z in &ship.vertical_zones {
        for (k, &x) in z.x.iter().enumerate() {
            let (px, _) = f.p(Vec2::new(x, 0.0));
            let _ = writeln!(
                out,
                r#"<line x1="{px:.1}" y1="{:.1}" x2="{px:.1}" y2="{:.1}" stroke="{C_ZONE}" stroke-width="1.3" stroke-dasharray="6,4"/>"#,
                top - 2.0,
                bottom + 34.0
            );
            if k == 0 {
                let (qx, _) = f.p(Vec2::new((z.x[0] + z.x[1]) * 0.5, 0.0));
                let _ = writeln!(
                    out,
                    r#"<text x="{qx:.1}" y="{:.1}" font-size="10" fill="{C_ZONE}" text-anchor="middle">{}</text>"#,
                    bottom + 42.0,
                    esc(&z.id)
                );
            }
        }
    }
    axis(out, f, b, bottom);
    out.push_str("</g>\n");
}

/// A public space's label from its id: the part after the deck prefix, without the
/// running number (`4-main-restaurant-1` → `main restaurant`).
fn room_label(id: &str) -> String {
    let mut parts: Vec<&str> = id.split('-').collect();
    if parts.len() > 1 && parts[0].chars().all(|c| c.is_ascii_digit()) {
        parts.remove(0);
    }
    if parts.len() > 1
        && parts.last().is_some_and(|p| {
            p.trim_start_matches(['p', 's'])
                .chars()
                .all(|c| c.is_ascii_digit())
        })
    {
        parts.pop();
    }
    parts.join(" ")
}

/// Unit normal of a boundary segment pointing away from the free side.
fn outward(deck: &Deck, seg: &Segment) -> Vec2 {
    let n = (seg.b - seg.a).perp().normalized();
    let m = seg.midpoint();
    if is_free(deck, m + n * 0.2) { -n } else { n }
}

/// Frame positions every 10 m and a scale bar.
fn axis(out: &mut String, f: &Frame, b: &Aabb, bottom: f64) {
    let y = bottom + 12.0;
    let first = (f.x0 / 10.0).ceil() as i64;
    let last = (b.max.x / 10.0).floor() as i64;
    for k in first..=last {
        let x = k as f64 * 10.0;
        let (px, _) = f.p(Vec2::new(x, 0.0));
        let _ = writeln!(
            out,
            r##"<line x1="{px:.1}" y1="{:.1}" x2="{px:.1}" y2="{:.1}" stroke="#777"/><text x="{px:.1}" y="{:.1}" font-size="9" fill="#555" text-anchor="middle">{}</text>"##,
            y,
            y + 4.0,
            y + 13.0,
            k * 10
        );
    }
    // Scale bar: 0, 10, 20 m.
    let (ex, _) = f.p(Vec2::new(b.max.x, 0.0));
    let sx = ex - 20.0 * f.s - 36.0;
    let sy = bottom + 50.0;
    for k in 0..2 {
        let fill = if k == 0 { "#222" } else { "white" };
        let _ = writeln!(
            out,
            r##"<rect x="{:.1}" y="{sy:.1}" width="{:.1}" height="4" fill="{fill}" stroke="#222" stroke-width="0.6"/>"##,
            sx + f64::from(k) * 10.0 * f.s,
            10.0 * f.s
        );
    }
    let _ = writeln!(
        out,
        r##"<text x="{:.1}" y="{:.1}" font-size="9" fill="#222">20 m</text>"##,
        sx + 20.0 * f.s + 4.0,
        sy + 5.0
    );
}

fn route_layer(out: &mut String, r: &Routes, d: usize, f: &Frame) {
    let dr = &r.decks[d];
    let Some(field) = r.field(&None) else {
        return;
    };
    let costs = &field.cost[dr.first_node..dr.first_node + dr.tree.cells.len()];
    let max = r
        .field(&None)
        .map(|fl| {
            fl.cost
                .iter()
                .copied()
                .filter(|c| c.is_finite())
                .fold(1.0, f64::max)
        })
        .unwrap_or(1.0);
    out.push_str(r#"<g opacity="0.75">"#);
    for (c, &cost) in dr.tree.cells.iter().zip(costs) {
        let (x, y) = f.p(Vec2::new(c.min.x, c.min.y + c.size));
        let fill = if cost.is_finite() {
            ramp(cost / max)
        } else {
            "#ff00ff".into()
        };
        let _ = write!(
            out,
            r#"<rect x="{x:.1}" y="{y:.1}" width="{w:.1}" height="{w:.1}" fill="{fill}" stroke="white" stroke-width="0.3"/>"#,
            w = c.size * f.s
        );
    }
    out.push_str("</g>\n<g stroke=\"");
    out.push_str(C_EDGE);
    out.push_str("\" stroke-width=\"0.4\" opacity=\"0.6\">");
    for (i, ns) in dr.tree.neighbours.iter().enumerate() {
        for &(j, _) in ns {
            if (j as usize) > i {
                let a = dr.tree.cells[i].centre;
                let b = dr.tree.cells[j as usize].centre;
                let (x1, y1) = f.p(a);
                let (x2, y2) = f.p(b);
                let _ = write!(
                    out,
                    r#"<line x1="{x1:.1}" y1="{y1:.1}" x2="{x2:.1}" y2="{y2:.1}"/>"#
                );
            }
        }
    }
    out.push_str("</g>\n");
}
