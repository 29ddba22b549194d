//! Drawing primitives of a deck under construction, every coordinate rounded to the millimetre.

use crate::geometry::{Segment, Vec2};
use crate::ship::layout::{Area, Deck, Poi, PoiKind, Polygon, Surface};

pub(super) fn mm(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

pub(super) fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Polygon {
    let (x0, x1) = (mm(x0.min(x1)), mm(x0.max(x1)));
    let (y0, y1) = (mm(y0.min(y1)), mm(y0.max(y1)));
    vec![
        Vec2::new(x0, y0),
        Vec2::new(x1, y0),
        Vec2::new(x1, y1),
        Vec2::new(x0, y1),
    ]
}

pub(super) fn seg(a: (f64, f64), b: (f64, f64)) -> Segment {
    Segment::new(Vec2::new(mm(a.0), mm(a.1)), Vec2::new(mm(b.0), mm(b.1)))
}

/// A deck under construction.
pub(super) struct DeckBuilder {
    pub(super) deck: Deck,
}

impl DeckBuilder {
    pub(super) fn walk(&mut self, ring: Polygon) {
        self.deck.walkable.push(Area {
            outer: ring,
            holes: Vec::new(),
            surface: Surface::Interior,
        });
    }
    pub(super) fn poi(
        &mut self,
        id: String,
        kind: PoiKind,
        polygon: Polygon,
        berths: u32,
        capacity: u32,
    ) {
        self.deck.pois.push(Poi {
            id,
            kind,
            polygon,
            berths,
            capacity,
        });
    }
    /// A door strip joining a room (its wall at `y_room`) to a corridor (at `y_corr`),
    /// centred at `x`, `w` wide.
    pub(super) fn door_y(&mut self, x: f64, w: f64, y_room: f64, y_corr: f64) {
        self.walk(rect(x - w * 0.5, y_room, x + w * 0.5, y_corr));
    }
    pub(super) fn door_x(&mut self, y: f64, w: f64, x_room: f64, x_lobby: f64) {
        self.walk(rect(x_room, y - w * 0.5, x_lobby, y + w * 0.5));
    }
    pub(super) fn obstacle(&mut self, ring: Polygon) {
        self.deck.obstacles.push(ring);
    }
    pub(super) fn rail(&mut self, a: (f64, f64), b: (f64, f64)) {
        self.deck.handrails.push(vec![
            Vec2::new(mm(a.0), mm(a.1)),
            Vec2::new(mm(b.0), mm(b.1)),
        ]);
    }
}
