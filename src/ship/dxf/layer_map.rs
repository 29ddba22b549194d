//! The layer map (`--layers MAP.json`): which drawing layers hold what, which decks the
//! drawings show, and how the drawing lies in the ship frame. Every field is optional.

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::geometry::Vec2;

/// What a layer's entities are.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Deserialize)]
pub enum Role {
    /// Closed outlines of where people walk, and their holes.
    #[serde(rename = "WALKABLE")]
    Walkable,
    /// Closed outlines or circles nobody may enter.
    #[serde(rename = "OBSTACLE")]
    Obstacle,
    /// A line across an opening to safety.
    #[serde(rename = "EXIT")]
    Exit,
    /// A line across a door opening between two walkable outlines.
    #[serde(rename = "DOOR")]
    Door,
    /// A stair's closed footprint and the lines of its foot and head.
    #[serde(rename = "STAIR")]
    Stair,
    /// The id of the deck a stair leads to, a text inside its footprint.
    #[serde(rename = "STAIR_TO")]
    StairTo,
}

impl Role {
    pub const ALL: [Role; 6] = [
        Role::Walkable,
        Role::Obstacle,
        Role::Exit,
        Role::Door,
        Role::Stair,
        Role::StairTo,
    ];

    /// The default layer name, which is also the role's name in the map.
    pub fn default_layer(self) -> &'static str {
        match self {
            Role::Walkable => "WALKABLE",
            Role::Obstacle => "OBSTACLE",
            Role::Exit => "EXIT",
            Role::Door => "DOOR",
            Role::Stair => "STAIR",
            Role::StairTo => "STAIR_TO",
        }
    }
}

/// One layer name or several.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Names {
    One(String),
    Many(Vec<String>),
}

/// A direction of the drawing's axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
pub enum Axis {
    #[serde(rename = "+x")]
    PlusX,
    #[serde(rename = "-x")]
    MinusX,
    #[serde(rename = "+y")]
    PlusY,
    #[serde(rename = "-y")]
    MinusY,
}

impl Axis {
    fn unit(self) -> Vec2 {
        match self {
            Axis::PlusX => Vec2::new(1.0, 0.0),
            Axis::MinusX => Vec2::new(-1.0, 0.0),
            Axis::PlusY => Vec2::new(0.0, 1.0),
            Axis::MinusY => Vec2::new(0.0, -1.0),
        }
    }
}

/// A deck the drawings show.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeckSpec {
    pub id: String,
    #[serde(default)]
    pub name: String,
    /// Height of the deck in the ship frame [m]; `--deck-z` overrides.
    pub z: Option<f64>,
    /// The drawing it is in (its file name); may be left out when there is one drawing.
    pub file: Option<String>,
    /// The part of the model space it fills, two opposite corners in drawing units; for
    /// drawings that put several decks side by side.
    pub region: Option<[[f64; 2]; 2]>,
    /// The block (BLOCK definition) it is drawn as: its entities, moved by its INSERT when
    /// it is inserted once in the model space, else in block coordinates.
    pub block: Option<String>,
    /// The paper-space layout (tab) it is drawn in: that layout's entities.
    pub layout: Option<String>,
    /// Where the ship frame's origin lies on this deck, in drawing units (overrides the
    /// map's `origin`).
    pub origin: Option<[f64; 2]>,
}

/// The whole map.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LayerMap {
    /// The ship's name (default: the first drawing's).
    pub name: Option<String>,
    /// Role (`WALKABLE`, …) → the drawing's layer name(s) for it.
    #[serde(default)]
    pub layers: BTreeMap<Role, Names>,
    /// Layers that hold nothing for the import (dimensions, title block, hatching): not
    /// reported as unknown.
    #[serde(default)]
    pub ignore: Vec<String>,
    /// The drawing direction of the bow (the ship's +x).
    #[serde(default = "plus_x")]
    pub bow: Axis,
    /// The drawing direction of port (the ship's +y).
    #[serde(default = "plus_y")]
    pub port: Axis,
    /// Where the ship frame's origin (midships, or frame 0, on the centreline) lies in
    /// the drawing [drawing units].
    #[serde(default)]
    pub origin: [f64; 2],
    #[serde(default)]
    pub decks: Vec<DeckSpec>,
}

fn plus_x() -> Axis {
    Axis::PlusX
}
fn plus_y() -> Axis {
    Axis::PlusY
}

impl Default for LayerMap {
    fn default() -> Self {
        LayerMap {
            name: None,
            layers: BTreeMap::new(),
            ignore: Vec::new(),
            bow: Axis::PlusX,
            port: Axis::PlusY,
            origin: [0.0, 0.0],
            decks: Vec::new(),
        }
    }
}

impl LayerMap {
    /// The role of a drawing layer, if it has one. Layer names compare without case, as
    /// CAD programs treat them.
    pub fn role(&self, layer: &str) -> Option<Role> {
        Role::ALL.into_iter().find(|r| {
            let eq = |n: &str| n.eq_ignore_ascii_case(layer);
            match self.layers.get(r) {
                None => eq(r.default_layer()),
                Some(Names::One(n)) => eq(n),
                Some(Names::Many(ns)) => ns.iter().any(|n| eq(n)),
            }
        })
    }

    pub fn ignored(&self, layer: &str) -> bool {
        self.ignore.iter().any(|n| n.eq_ignore_ascii_case(layer))
    }

    /// Bow and port as given, if they are at right angles.
    pub fn axes(&self) -> Result<(Vec2, Vec2), String> {
        let (b, p) = (self.bow.unit(), self.port.unit());
        if b.dot(p) != 0.0 {
            return Err(format!(
                "bow and port must be at right angles, got {:?} and {:?}",
                self.bow, self.port
            ));
        }
        Ok((b, p))
    }
}

/// From drawing coordinates to the ship frame [m] and back.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Metres per drawing unit.
    pub scale: f64,
    pub origin: Vec2,
    pub bow: Vec2,
    pub port: Vec2,
}

impl Frame {
    pub fn to_ship(&self, p: Vec2) -> Vec2 {
        let d = p - self.origin;
        Vec2::new(d.dot(self.bow), d.dot(self.port)) * self.scale
    }
    pub fn to_drawing(&self, q: Vec2) -> Vec2 {
        self.origin + (self.bow * q.x + self.port * q.y) * (1.0 / self.scale)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_renamed_role_is_found_by_its_new_name_only() {
        let m: LayerMap = serde_json::from_str(
            r#"{"layers": {"WALKABLE": ["A-FLOR", "A-DECK"], "EXIT": "A-EXIT"}}"#,
        )
        .unwrap();
        assert_eq!(m.role("a-flor"), Some(Role::Walkable));
        assert_eq!(m.role("A-DECK"), Some(Role::Walkable));
        assert_eq!(m.role("WALKABLE"), None);
        assert_eq!(m.role("A-EXIT"), Some(Role::Exit));
        assert_eq!(m.role("OBSTACLE"), Some(Role::Obstacle));
    }

    #[test]
    fn a_bow_to_the_left_puts_port_down_and_the_frame_inverts() {
        let m: LayerMap = serde_json::from_str(r#"{"bow": "-x", "port": "-y"}"#).unwrap();
        let (bow, port) = m.axes().unwrap();
        let f = Frame {
            scale: 0.001,
            origin: Vec2::new(1000.0, 500.0),
            bow,
            port,
        };
        let q = f.to_ship(Vec2::new(0.0, 0.0));
        assert_eq!(q, Vec2::new(1.0, 0.5));
        assert_eq!(f.to_drawing(q), Vec2::ZERO);
        let bad: LayerMap = serde_json::from_str(r#"{"bow": "+x", "port": "-x"}"#).unwrap();
        assert!(bad.axes().is_err());
    }
}
