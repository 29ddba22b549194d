//! Density and bottleneck maps. Method: cell counts — every `DENSITY_DT` the people on
//! each deck are counted in square cells of `DENSITY_CELL` (1 m², so a count is a density
//! in p/m²); per cell we keep the peak and the time spent above the IMO congestion
//! density (4 p/m², MSC.1/Circ.1533). Cells at walls are counted over their whole area,
//! which under-reads density there (a conservative choice for a flag).

use serde::{Deserialize, Serialize};

use crate::geometry::Vec2;

pub use crate::crowd::density::{CONGESTION_DENSITY, DENSITY_CELL, DENSITY_DT, DeckDensity};

/// IMO congestion duration as a share of the assembly time [-].
pub const CONGESTION_SHARE: f64 = 0.1;

/// Fruin's level of service for walkways (Fruin 1971), from density [p/m²]:
/// A < 0.31, B < 0.43, C < 0.72, D < 1.08, E < 2.17, F above.
pub fn fruin_level(density: f64) -> char {
    match density {
        d if d < 0.31 => 'A',
        d if d < 0.43 => 'B',
        d if d < 0.72 => 'C',
        d if d < 1.08 => 'D',
        d if d < 2.17 => 'E',
        _ => 'F',
    }
}

/// A deck's density map over all replications.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DensityMap {
    pub deck: String,
    pub origin: [f64; 2],
    pub cell_m: f64,
    pub nx: usize,
    pub ny: usize,
    /// Mean over replications of each cell's peak density [p/m²].
    pub peak_density: Vec<f32>,
    /// Mean over replications of the time at ≥ 4 p/m² [s].
    pub congested_s: Vec<f32>,
    /// Fruin level of service of the mean peak density, per cell.
    pub level_of_service: String,
}

/// One place where people jam.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bottleneck {
    pub deck: String,
    /// The nearest exit, stair or point of interest, and where the jam is [m].
    pub place: String,
    pub at: [f64; 2],
    /// Mean over replications of the peak density in its worst cell [p/m²].
    pub peak_density: f64,
    /// Mean time at ≥ 4 p/m² in its worst cell [s].
    pub congested_s: f64,
    /// Share of the assembly time (mean evacuation time) at ≥ 4 p/m².
    pub congested_share: f64,
    /// IMO rule: more than 4 p/m² for more than 10 % of the assembly time.
    pub imo_congestion: bool,
    pub level_of_service: char,
}

/// The running sum of one deck's per-replication records (all with the same grid): what
/// the map needs, so that each replication's record can be dropped once added and the
/// memory of a scenario does not grow with its replications.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DensitySum {
    origin: [f64; 2],
    cell_m: f64,
    nx: usize,
    ny: usize,
    /// Sum over runs of each cell's peak count (exact in integers).
    peak: Vec<u64>,
    /// Sum over runs of each cell's time at ≥ 4 p/m² [s].
    congested_s: Vec<f64>,
    runs: u32,
}

impl DensitySum {
    pub fn new(first: &DeckDensity) -> Self {
        let cells = first.nx * first.ny;
        DensitySum {
            origin: first.origin,
            cell_m: first.cell_m,
            nx: first.nx,
            ny: first.ny,
            peak: vec![0; cells],
            congested_s: vec![0.0; cells],
            runs: 0,
        }
    }

    pub fn add(&mut self, run: &DeckDensity) {
        for (s, &p) in self.peak.iter_mut().zip(&run.peak) {
            *s += u64::from(p);
        }
        for (s, &c) in self.congested_s.iter_mut().zip(&run.congested_s) {
            *s += f64::from(c);
        }
        self.runs += 1;
    }

    fn merge(&mut self, other: &DensitySum) {
        for (s, &p) in self.peak.iter_mut().zip(&other.peak) {
            *s += p;
        }
        for (s, &c) in self.congested_s.iter_mut().zip(&other.congested_s) {
            *s += c;
        }
        self.runs += other.runs;
    }

    /// The mean map over the runs added.
    pub fn map(&self, deck: &str) -> Option<DensityMap> {
        if self.runs == 0 {
            return None;
        }
        let n = f64::from(self.runs);
        let area = self.cell_m * self.cell_m;
        let peak: Vec<f32> = self
            .peak
            .iter()
            .map(|&p| (p as f64 / area / n) as f32)
            .collect();
        Some(DensityMap {
            deck: deck.to_string(),
            origin: self.origin,
            cell_m: self.cell_m,
            nx: self.nx,
            ny: self.ny,
            level_of_service: peak.iter().map(|&d| fruin_level(f64::from(d))).collect(),
            peak_density: peak,
            congested_s: self.congested_s.iter().map(|&c| (c / n) as f32).collect(),
        })
    }
}

/// Running sums of every deck's records over the runs added. The sums are exact (integer
/// peak counts; congested times in multiples of `DENSITY_DT` = 0.5 s, exact in f64), so
/// the runs may be added in any order and the maps are the same for any thread count.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ShipDensity {
    decks: Vec<Option<DensitySum>>,
}

impl ShipDensity {
    /// Add one replication's records (one per deck).
    pub fn add(&mut self, run: &[DeckDensity]) {
        if self.decks.len() < run.len() {
            self.decks.resize(run.len(), None);
        }
        for (sum, r) in self.decks.iter_mut().zip(run) {
            sum.get_or_insert_with(|| DensitySum::new(r)).add(r);
        }
    }

    /// Add the sums of other runs (the same ship's): a part's runs to the others'.
    pub fn merge(&mut self, other: &ShipDensity) {
        if self.decks.len() < other.decks.len() {
            self.decks.resize(other.decks.len(), None);
        }
        for (sum, o) in self.decks.iter_mut().zip(&other.decks) {
            match (sum.as_mut(), o) {
                (Some(s), Some(o)) => s.merge(o),
                (None, Some(o)) => *sum = Some(o.clone()),
                (_, None) => {}
            }
        }
    }

    /// The mean map of deck `d` over the runs added.
    pub fn map(&self, d: usize, deck: &str) -> Option<DensityMap> {
        self.decks.get(d)?.as_ref()?.map(deck)
    }
}

/// Mean of per-replication records of one deck (all with the same grid).
pub fn aggregate(deck: &str, runs: &[&DeckDensity]) -> Option<DensityMap> {
    let mut sum = DensitySum::new(runs.first()?);
    for r in runs {
        sum.add(r);
    }
    sum.map(deck)
}

/// Ranked bottlenecks of a map: cells at or above `min_density` grouped into 8-connected
/// clusters, each reported at its worst cell, worst first (by congested time, then peak).
pub fn bottlenecks(
    map: &DensityMap,
    assembly_s: f64,
    min_density: f64,
    name: impl Fn(Vec2) -> String,
) -> Vec<Bottleneck> {
    let (nx, ny) = (map.nx, map.ny);
    let hot: Vec<bool> = map
        .peak_density
        .iter()
        .map(|&d| f64::from(d) >= min_density)
        .collect();
    let mut seen = vec![false; nx * ny];
    let mut out = Vec::new();
    for start in 0..nx * ny {
        if !hot[start] || seen[start] {
            continue;
        }
        let mut stack = vec![start];
        seen[start] = true;
        let mut worst = start;
        while let Some(c) = stack.pop() {
            let key = |k: usize| (map.congested_s[k], map.peak_density[k]);
            if key(c) > key(worst) {
                worst = c;
            }
            let (x, y) = ((c % nx) as isize, (c / nx) as isize);
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (u, v) = (x + dx, y + dy);
                    if u >= 0 && v >= 0 && (u as usize) < nx && (v as usize) < ny {
                        let k = v as usize * nx + u as usize;
                        if hot[k] && !seen[k] {
                            seen[k] = true;
                            stack.push(k);
                        }
                    }
                }
            }
        }
        let at = Vec2::new(
            map.origin[0] + ((worst % nx) as f64 + 0.5) * map.cell_m,
            map.origin[1] + ((worst / nx) as f64 + 0.5) * map.cell_m,
        );
        let peak = f64::from(map.peak_density[worst]);
        let congested_s = f64::from(map.congested_s[worst]);
        let share = if assembly_s > 0.0 {
            congested_s / assembly_s
        } else {
            0.0
        };
        out.push(Bottleneck {
            deck: map.deck.clone(),
            place: name(at),
            at: [at.x, at.y],
            peak_density: peak,
            congested_s,
            congested_share: share,
            imo_congestion: share > CONGESTION_SHARE,
            level_of_service: fruin_level(peak),
        });
    }
    out.sort_by(|a, b| {
        b.congested_s
            .total_cmp(&a.congested_s)
            .then(b.peak_density.total_cmp(&a.peak_density))
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fruin_levels_bracket_the_published_limits() {
        assert_eq!(fruin_level(0.2), 'A');
        assert_eq!(fruin_level(0.5), 'C');
        assert_eq!(fruin_level(1.5), 'E');
        assert_eq!(fruin_level(4.5), 'F');
    }

    #[test]
    fn one_cluster_is_one_bottleneck_flagged_by_the_imo_rule() {
        let mut d = DeckDensity::new(Vec2::new(0.0, 0.0), Vec2::new(5.0, 5.0));
        let mut s = crate::crowd::density::DensityScratch::default();
        for _ in 0..40 {
            d.sample(
                [Vec2::new(1.5, 1.5); 5]
                    .into_iter()
                    .chain([Vec2::new(2.5, 1.5); 4]),
                &mut s,
            );
        }
        let map = aggregate("d", &[&d]).unwrap();
        let b = bottlenecks(&map, 100.0, CONGESTION_DENSITY, |_| "door".into());
        assert_eq!(b.len(), 1);
        assert!(b[0].imo_congestion, "20 s of 100 s above 4 p/m²");
        assert_eq!(b[0].at, [1.5, 1.5]);
    }
}
