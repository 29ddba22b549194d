//! The density recorder a replication writes into: every `DENSITY_DT` the people on each
//! deck are counted in square cells of `DENSITY_CELL` (1 m², so a count is a density in
//! p/m²). The maps and bottlenecks over replications are `analysis::density`.

use serde::Serialize;

use crate::geometry::Vec2;

/// Cell side [m].
pub const DENSITY_CELL: f64 = 1.0;
/// Sampling interval [s].
pub const DENSITY_DT: f64 = 0.5;
/// IMO congestion density [p/m²] (MSC.1/Circ.1533, advanced analysis).
pub const CONGESTION_DENSITY: f64 = 4.0;

/// Density record of one deck over one replication.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DeckDensity {
    /// Lower-left corner of cell (0, 0) [m].
    pub origin: [f64; 2],
    pub cell_m: f64,
    pub nx: usize,
    pub ny: usize,
    /// Highest count per cell seen in any sample (row-major, y outer).
    pub peak: Vec<u16>,
    /// Time each cell spent at or above 4 p/m² [s].
    pub congested_s: Vec<f32>,
    /// Sum of counts over samples, for the mean density [p·samples].
    pub occupancy: Vec<u32>,
    pub samples: u32,
}

impl DeckDensity {
    pub fn new(min: Vec2, max: Vec2) -> Self {
        let nx = (((max.x - min.x) / DENSITY_CELL).ceil() as usize).max(1);
        let ny = (((max.y - min.y) / DENSITY_CELL).ceil() as usize).max(1);
        DeckDensity {
            origin: [min.x, min.y],
            cell_m: DENSITY_CELL,
            nx,
            ny,
            peak: vec![0; nx * ny],
            congested_s: vec![0.0; nx * ny],
            occupancy: vec![0; nx * ny],
            samples: 0,
        }
    }

    fn cell(&self, p: Vec2) -> Option<usize> {
        // Truncation is the floor for the non-negative (`floor` is a libm call at the
        // x86-64 baseline); NaN fails the test.
        let i = (p.x - self.origin[0]) / self.cell_m;
        let j = (p.y - self.origin[1]) / self.cell_m;
        (i >= 0.0 && j >= 0.0 && (i as usize) < self.nx && (j as usize) < self.ny)
            .then(|| j as usize * self.nx + i as usize)
    }

    /// Add one sample: the positions of everyone on this deck now. The cost follows the
    /// number of people, not the size of the deck: only the cells someone stands in are
    /// visited.
    pub fn sample(&mut self, positions: impl Iterator<Item = Vec2>, scratch: &mut DensityScratch) {
        let DensityScratch { counts, occupied } = scratch;
        if counts.len() < self.nx * self.ny {
            counts.resize(self.nx * self.ny, 0);
        }
        for p in positions {
            if let Some(c) = self.cell(p) {
                if counts[c] == 0 {
                    occupied.push(c as u32);
                }
                counts[c] = counts[c].saturating_add(1);
            }
        }
        let area = self.cell_m * self.cell_m;
        for &c in occupied.iter() {
            let c = c as usize;
            let n = std::mem::take(&mut counts[c]);
            self.peak[c] = self.peak[c].max(n);
            self.occupancy[c] += u32::from(n);
            if f64::from(n) / area >= CONGESTION_DENSITY {
                self.congested_s[c] += DENSITY_DT as f32;
            }
        }
        occupied.clear();
        self.samples += 1;
    }
}

/// Scratch of `DeckDensity::sample`, shared by the decks of a replication: counts per
/// cell (all zero between samples) and the cells counted into.
#[derive(Debug, Default)]
pub struct DensityScratch {
    counts: Vec<u16>,
    occupied: Vec<u32>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_per_square_metre_and_congestion_time() {
        let mut d = DeckDensity::new(Vec2::new(0.0, 0.0), Vec2::new(3.0, 2.0));
        let mut scratch = DensityScratch::default();
        let crowd = [Vec2::new(0.5, 0.5); 5];
        for _ in 0..4 {
            d.sample(crowd.iter().copied(), &mut scratch);
        }
        d.sample([Vec2::new(2.5, 1.5)].into_iter(), &mut scratch);
        // Outside the grid (left, below, beyond, not a number): not counted.
        let outside = [
            Vec2::new(-0.5, 0.5),
            Vec2::new(0.5, -0.01),
            Vec2::new(3.5, 0.5),
            Vec2::new(f64::NAN, 0.5),
        ];
        d.sample(outside.into_iter(), &mut scratch);
        assert_eq!(d.occupancy.iter().sum::<u32>(), 4 * 5 + 1);
        assert_eq!(d.peak[0], 5);
        assert!((d.congested_s[0] - 4.0 * DENSITY_DT as f32).abs() < 1e-6);
        assert_eq!(d.peak[d.nx + 2], 1);
        assert_eq!(d.samples, 6);
    }
}
