//! Neighbours of each agent: a uniform grid over all decks (cell ≈ interaction cutoff).
//! Every step the agents on decks are sorted by cell, and what their neighbours' forces
//! read of them is copied into one array in that order, so the neighbour loop walks
//! contiguous memory instead of chasing indices through a dozen per-agent arrays.

use std::cell::{Cell, Ref, RefCell};

use crate::crowd::World;
use crate::crowd::pairs::Lanes;
use crate::geometry::Vec2;

/// What the force on one agent reads of a neighbour, frozen for the step.
#[derive(Clone, Copy, Debug)]
pub(super) struct Neighbour {
    pub pos: Vec2,
    pub vel: Vec2,
    /// Desired direction.
    pub heading: Vec2,
    pub radius: f64,
    pub frustration: f64,
    /// Route cost to safety at the last re-plan (who gives way at a door).
    pub cost: f64,
    pub index: u32,
    /// Walking (rather than still waiting for the alarm).
    pub walking: bool,
}

/// Neighbour grid over all decks, rebuilt every step.
pub(super) struct NeighbourGrid {
    cell: f64,
    /// Per deck: origin, nx, ny, offset of its first cell.
    decks: Vec<(Vec2, usize, usize, usize)>,
    /// Per cell, the range of `near` it holds (empty unless touched this step).
    ranges: Vec<(u32, u32)>,
    touched: Vec<u32>,
    /// (cell, !agent) of every agent on a deck, sorted: by cell, then by descending
    /// agent index within a cell (the order the forces have always been summed in).
    keys: Vec<(u32, u32)>,
    /// Per agent: among `keys`.
    listed: Vec<bool>,
    near: Vec<Neighbour>,
    /// What the pair forces read of `near`, in single-precision lanes: laid out on the
    /// first crowded person of a step (`lanes`), so that a step with nobody in a crowd
    /// (most of a ship's) does not pay for them.
    lanes: RefCell<Lanes>,
    lanes_laid: Cell<bool>,
    /// Per agent on a deck: their place in `near`.
    slot: Vec<u32>,
}

impl NeighbourGrid {
    pub(super) fn new(world: &World, cell: f64) -> Self {
        let mut decks = Vec::new();
        let mut total = 0;
        for dr in &world.routes.decks {
            let b = dr.map.bounds;
            let nx = (b.width() / cell).ceil() as usize + 1;
            let ny = (b.height() / cell).ceil() as usize + 1;
            decks.push((b.min, nx, ny, total));
            total += nx * ny;
        }
        NeighbourGrid {
            cell,
            decks,
            ranges: vec![(0, 0); total],
            touched: Vec::new(),
            keys: Vec::new(),
            listed: Vec::new(),
            near: Vec::new(),
            lanes: RefCell::default(),
            lanes_laid: Cell::new(false),
            slot: Vec::new(),
        }
    }

    #[inline]
    fn coords(&self, deck: usize, p: Vec2) -> (usize, usize) {
        let (o, nx, ny, _) = self.decks[deck];
        let cx = (((p.x - o.x) / self.cell).max(0.0) as usize).min(nx - 1);
        let cy = (((p.y - o.y) / self.cell).max(0.0) as usize).min(ny - 1);
        (cx, cy)
    }

    #[inline]
    fn index(&self, deck: usize, p: Vec2) -> usize {
        let (cx, cy) = self.coords(deck, p);
        let (_, nx, _, off) = self.decks[deck];
        off + cy * nx + cx
    }

    /// Sort the agents on decks by cell and copy what neighbours read of each with
    /// `neighbour(i)`. Only the cells used last time are cleared, so the cost follows the
    /// number of people, not the size of the ship.
    pub(super) fn rebuild(
        &mut self,
        on_deck: impl Fn(usize) -> bool,
        deck: &[u32],
        pos: &[Vec2],
        neighbour: impl Fn(usize) -> Neighbour,
    ) {
        for &c in &self.touched {
            self.ranges[c as usize] = (0, 0);
        }
        self.touched.clear();
        // Last step's order, with everyone's cell looked up again: people move little in a
        // step, so the keys come nearly sorted and the (run-detecting) sort is short.
        self.listed.resize(pos.len(), false);
        let mut keys = std::mem::take(&mut self.keys);
        keys.retain_mut(|(c, not_i)| {
            let i = !*not_i as usize;
            let keep = on_deck(i);
            if keep {
                *c = self.index(deck[i] as usize, pos[i]) as u32;
            }
            self.listed[i] = keep;
            keep
        });
        for i in 0..pos.len() {
            if on_deck(i) && !self.listed[i] {
                keys.push((self.index(deck[i] as usize, pos[i]) as u32, !(i as u32)));
                self.listed[i] = true;
            }
        }
        // Keys are distinct, so the stable sort gives the one order there is.
        keys.sort();
        self.keys = keys;
        self.near.clear();
        self.lanes_laid.set(false);
        self.slot.resize(pos.len(), 0);
        for (k, &(c, not_i)) in self.keys.iter().enumerate() {
            let k = k as u32;
            let r = &mut self.ranges[c as usize];
            if k > 0 && r.1 == k {
                r.1 = k + 1;
            } else {
                // First agent of this cell (its range was cleared).
                *r = (k, k + 1);
                self.touched.push(c);
            }
            let i = !not_i as usize;
            self.near.push(neighbour(i));
            self.slot[i] = k;
        }
    }

    /// The neighbours of `p` on `deck` (`p`'s own agent among them): three runs of
    /// places in the step's array, one a row of the 3×3 cells around `p` (the three cells
    /// of a row are adjacent in the array), in the order the cells hold them.
    #[inline]
    pub(super) fn runs(&self, deck: usize, p: Vec2) -> [(u32, u32); 3] {
        let (cx, cy) = self.coords(deck, p);
        let (_, nx, ny, off) = self.decks[deck];
        let (x0, x1) = (cx.saturating_sub(1), (cx + 1).min(nx - 1));
        // Each row's run: from its first occupied cell's start to its last's end.
        let mut runs = [(0u32, 0u32); 3];
        for (run, y) in runs
            .iter_mut()
            .zip(cy.saturating_sub(1)..=(cy + 1).min(ny - 1))
        {
            let row = &self.ranges[off + y * nx + x0..=off + y * nx + x1];
            if let Some(start) = row.iter().find(|r| r.1 > r.0).map(|r| r.0) {
                let end = row.iter().rev().find(|r| r.1 > r.0).map_or(start, |r| r.1);
                *run = (start, end);
            }
        }
        runs
    }

    /// The step's neighbours (places as in `runs`).
    pub(super) fn near(&self) -> &[Neighbour] {
        &self.near
    }

    /// The step's neighbours in lanes (places as in `runs`).
    pub(super) fn lanes(&self) -> Ref<'_, Lanes> {
        if !self.lanes_laid.replace(true) {
            self.lanes.borrow_mut().lay_out(&self.near);
        }
        self.lanes.borrow()
    }

    /// Agent i's place in the step's array (if on a deck at the step's start).
    pub(super) fn slot(&self, i: usize) -> u32 {
        self.slot[i]
    }

    /// The neighbour at place `k` of the step's array (places as in `runs`).
    #[inline]
    pub(super) fn get(&self, k: u32) -> &Neighbour {
        &self.near[k as usize]
    }
}
