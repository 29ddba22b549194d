//! Embarkation and launching (E + L) from the ship's muster list (issue 33, item 4): each
//! craft boarded at its door or chute rate, lowered at the LSA Code's speed from its
//! davit height, released and cleared; craft past their appliances' list or trim limit
//! lost and their people re-assigned; E + L per station and for the ship against SOLAS
//! III/21.1.4's 30 min. Pure: a ship and an attitude in, a plan out. Every parameter
//! with its source is in `docs/abandonment.md`.
//!
//! Attitude as in `flood`: heel φ > 0 starboard down, trim τ > 0 bow down [rad].

use serde::Serialize;

use crate::ship::layout::Ship;
use crate::ship::muster::{self, CraftKind, Muster, Side};

/// SOLAS III/21.1.4: every craft launched with its full complement within 30 min of the
/// abandon-ship signal [s].
pub const SOLAS_LIMIT_S: f64 = 1800.0;
/// LSA Code 4.4.3.1: a passenger ship's lifeboat boarded by its full complement within
/// 10 min of the instruction to board [s].
pub const LSA_BOARDING_LIMIT_S: f64 = 600.0;
/// Lifeboat boarding rate through its door [persons/min] (ASSUMED: no trials data at
/// hand; 150 persons in 7.5 min, 3 s a person, inside the 4 s the LSA Code's 10 min for
/// 150 allows).
pub const LIFEBOAT_BOARDING_PER_MIN: f64 = 20.0;

/// The model's parameters, each with its source (`docs/abandonment.md`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Params {
    /// Default lifeboat boarding rate [persons/s] (ASSUMED, see
    /// [`LIFEBOAT_BOARDING_PER_MIN`]).
    pub lifeboat_boarding_per_s: f64,
    /// Lifeboat: release of the on-load hooks once afloat and casting off the falls [s]
    /// (ASSUMED).
    pub lifeboat_release_s: f64,
    /// Lifeboat: engine ahead and clear of the ship's side [s] (ASSUMED).
    pub lifeboat_clearing_s: f64,
    /// MES: deploying and inflating the chute and its first raft [s] (full-scale trials
    /// quoted in an IMO worked example: 150 s).
    pub mes_deploy_s: f64,
    /// MES: releasing the last loaded raft from the platform and clearing it [s]
    /// (ASSUMED).
    pub mes_clearing_s: f64,
    /// List the launching appliances are designed for [rad] (LSA Code 6.1.1.1 and
    /// 6.2.2.1.4: 20° either way).
    pub list_limit_rad: f64,
    /// Trim they are designed for [rad] (the same paragraphs: 10°).
    pub trim_limit_rad: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            lifeboat_boarding_per_s: LIFEBOAT_BOARDING_PER_MIN / 60.0,
            lifeboat_release_s: 60.0,
            lifeboat_clearing_s: 60.0,
            mes_deploy_s: 150.0,
            mes_clearing_s: 60.0,
            list_limit_rad: 20f64.to_radians(),
            trim_limit_rad: 10f64.to_radians(),
        }
    }
}

/// LSA Code 6.1.2.8: lowering speed S = 0.4 + 0.02 H [m/s], H the fall [m].
pub fn lowering_speed(h_m: f64) -> f64 {
    0.4 + 0.02 * h_m
}

/// The height above the water of the ship-frame point (x, y, z) with the ship heeled by
/// φ (starboard down) and trimmed by τ (bow down), no sinkage: z' = z cos φ cos τ +
/// y sin φ cos τ − x sin τ (rotation about x by φ, then about y by τ; `DESIGN.md` frames).
pub fn height_above_water(x: f64, y: f64, z: f64, heel_rad: f64, trim_rad: f64) -> f64 {
    (z * heel_rad.cos() + y * heel_rad.sin()) * trim_rad.cos() - x * trim_rad.sin()
}

/// Why a craft is lost.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Lost {
    /// On the high side with the list past the appliances' limit.
    HighSideList,
    /// Trim past the appliances' limit (every craft).
    Trim,
}

/// One craft in the plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CraftPlan {
    pub id: String,
    pub station: String,
    pub kind: CraftKind,
    pub side: Option<Side>,
    pub capacity: u32,
    pub lost: Option<Lost>,
    /// Persons it carries (a share of its station's, by capacity) [persons].
    pub persons: f64,
    /// Boarding or chute rate [persons/s].
    pub rate_per_s: f64,
    /// Time to board its full complement [s] (against LSA Code 4.4.3.1's 600 s for a
    /// lifeboat).
    pub full_boarding_s: f64,
    /// Fall from the davit head (lifeboat) or chute entrance (MES) to the water at this
    /// attitude [m].
    pub h_m: f64,
    /// Embarkation: its persons at its rate [s].
    pub e_s: f64,
    /// Launching: lifeboat H / S + release + clearing; MES deployment + clearing [s].
    pub l_s: f64,
    pub total_s: f64,
}

/// One station in the plan.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StationPlan {
    pub id: String,
    /// Passengers assigned and crew embarking here (the muster list).
    pub passengers: u64,
    pub crew: u64,
    /// Area capacity (0.35 m² a person).
    pub capacity: u64,
    /// Places in its craft, and in those not lost.
    pub places: u64,
    pub places_left: u64,
    /// Persons embarking here after re-assignment (own kept plus received).
    pub embarking: f64,
    /// Of its own persons, sent to other stations' craft.
    pub sent_elsewhere: f64,
    /// The critical craft's E, L and E + L [s] (0 when nobody embarks here).
    pub e_s: f64,
    pub l_s: f64,
    pub total_s: f64,
    pub critical_craft: Option<String>,
}

/// E + L for the ship at one attitude.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AbandonPlan {
    pub heel_rad: f64,
    pub trim_rad: f64,
    pub params: Params,
    pub per_station: Vec<StationPlan>,
    pub craft: Vec<CraftPlan>,
    /// Everyone on the muster list (passengers assigned and crew embarking).
    pub persons: u64,
    pub places: u64,
    pub places_left: u64,
    /// Persons without a place once the lost craft are gone.
    pub places_short: f64,
    pub lost_craft: Vec<String>,
    /// The critical station's E, L and E + L [s] (stations embark in parallel).
    pub e_s: f64,
    pub l_s: f64,
    pub total_s: f64,
    pub critical_station: Option<String>,
    /// SOLAS III/21.1.4's limit [s].
    pub limit_s: f64,
    /// Everyone has a place and the ship's E + L is within the limit.
    pub within_limit: bool,
}

/// [`plan_with`] the default parameters.
pub fn plan(ship: &Ship, m: &Muster, heel_rad: f64, trim_rad: f64) -> Result<AbandonPlan, String> {
    plan_with(ship, m, heel_rad, trim_rad, &Params::default())
}

/// E + L of the muster list `m` of `ship` at heel φ and trim τ [rad]. Call on a
/// validated ship; a bad attitude is an error.
///
/// Craft past the limits are lost: with |φ| above the list limit the high side's craft
/// (φ > 0: port), with |τ| above the trim limit all of them. A station's people fill its
/// surviving craft; the overflow goes to the nearest stations with places left (by the
/// distance between station centres and their decks' heights), and what remains has no
/// place. Each station's people share its craft by capacity; each craft is boarded and
/// launched at its own davit, all in parallel; a station's E + L is its slowest craft's,
/// the ship's its slowest station's.
pub fn plan_with(
    ship: &Ship,
    m: &Muster,
    heel_rad: f64,
    trim_rad: f64,
    p: &Params,
) -> Result<AbandonPlan, String> {
    let half_pi = std::f64::consts::FRAC_PI_2;
    if !(heel_rad.is_finite() && heel_rad.abs() < half_pi) {
        return Err(format!("heel: must be within ±90°, got {} rad", heel_rad));
    }
    if !(trim_rad.is_finite() && trim_rad.abs() < half_pi) {
        return Err(format!("trim: must be within ±90°, got {} rad", trim_rad));
    }
    for (i, c) in m.craft.iter().enumerate() {
        let r = c.rate_per_min.unwrap_or(p.lifeboat_boarding_per_s * 60.0);
        if !(r.is_finite() && r > 0.0) {
            return Err(format!(
                "muster.craft[{i}].rate_per_min: must be > 0 persons/min, got {r}"
            ));
        }
    }
    let loads = muster::loads(ship, m);
    let high = if heel_rad > 0.0 {
        Some(Side::Port)
    } else if heel_rad < 0.0 {
        Some(Side::Starboard)
    } else {
        None
    };
    let lost_of = |side: Option<Side>| {
        if trim_rad.abs() > p.trim_limit_rad {
            Some(Lost::Trim)
        } else if heel_rad.abs() > p.list_limit_rad && side.is_some() && side == high {
            Some(Lost::HighSideList)
        } else {
            None
        }
    };
    let mut craft: Vec<CraftPlan> = m
        .craft
        .iter()
        .map(|c| {
            let side = c.side();
            let rate_per_s = c
                .rate_per_min
                .map_or(p.lifeboat_boarding_per_s, |r| r / 60.0);
            CraftPlan {
                id: c.id.clone(),
                station: c.station.clone(),
                kind: c.kind,
                side,
                capacity: c.capacity,
                lost: lost_of(side),
                persons: 0.0,
                rate_per_s,
                full_boarding_s: f64::from(c.capacity) / rate_per_s,
                h_m: height_above_water(c.at.x, c.at.y, c.davit_z, heel_rad, trim_rad).max(0.0),
                e_s: 0.0,
                l_s: 0.0,
                total_s: 0.0,
            }
        })
        .collect();
    let station_of = |c: &CraftPlan| m.station_index(&c.station);
    let n = loads.len();
    let mut places = vec![0u64; n];
    let mut left = vec![0u64; n];
    for c in &craft {
        if let Some(i) = station_of(c) {
            places[i] += u64::from(c.capacity);
            if c.lost.is_none() {
                left[i] += u64::from(c.capacity);
            }
        }
    }
    // Own people first, then the overflow to the nearest stations with room.
    let own: Vec<f64> = loads.iter().map(|l| l.persons() as f64).collect();
    let mut embarking: Vec<f64> = (0..n).map(|i| own[i].min(left[i] as f64)).collect();
    let mut sent = vec![0.0; n];
    let mut short = 0.0;
    let z = |i: usize| {
        ship.deck_index(&loads[i].deck)
            .map_or(0.0, |d| ship.decks[d].z)
    };
    for i in 0..n {
        let mut over = own[i] - embarking[i];
        let mut order: Vec<usize> = (0..n).filter(|&j| j != i).collect();
        let dist = |j: usize| {
            let (a, b) = (loads[i].centre, loads[j].centre);
            (a.x - b.x).hypot(a.y - b.y) + (z(i) - z(j)).abs()
        };
        order.sort_by(|&a, &b| dist(a).total_cmp(&dist(b)).then(a.cmp(&b)));
        for j in order {
            if over <= 0.0 {
                break;
            }
            let room = left[j] as f64 - embarking[j];
            let moved = over.min(room.max(0.0));
            embarking[j] += moved;
            sent[i] += moved;
            over -= moved;
        }
        short += over.max(0.0);
    }
    // Each station's people share its surviving craft by capacity.
    for c in craft.iter_mut() {
        let Some(i) = m.station_index(&c.station) else {
            continue;
        };
        if c.lost.is_some() || left[i] == 0 {
            continue;
        }
        c.persons = embarking[i] * f64::from(c.capacity) / left[i] as f64;
        if c.persons > 0.0 {
            c.e_s = c.persons / c.rate_per_s;
            c.l_s = match c.kind {
                // LSA Code 6.1.2.8: lowered over H at S = 0.4 + 0.02 H
                CraftKind::Lifeboat => {
                    c.h_m / lowering_speed(c.h_m) + p.lifeboat_release_s + p.lifeboat_clearing_s
                }
                CraftKind::Mes => p.mes_deploy_s + p.mes_clearing_s,
            };
            c.total_s = c.e_s + c.l_s;
        }
    }
    let per_station: Vec<StationPlan> = loads
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let crit = craft
                .iter()
                .filter(|c| c.station == l.id && c.persons > 0.0)
                .max_by(|a, b| a.total_s.total_cmp(&b.total_s));
            StationPlan {
                id: l.id.clone(),
                passengers: l.passengers,
                crew: l.crew,
                capacity: l.capacity,
                places: places[i],
                places_left: left[i],
                embarking: embarking[i],
                sent_elsewhere: sent[i],
                e_s: crit.map_or(0.0, |c| c.e_s),
                l_s: crit.map_or(0.0, |c| c.l_s),
                total_s: crit.map_or(0.0, |c| c.total_s),
                critical_craft: crit.map(|c| c.id.clone()),
            }
        })
        .collect();
    let crit = per_station
        .iter()
        .filter(|s| s.critical_craft.is_some())
        .max_by(|a, b| a.total_s.total_cmp(&b.total_s));
    let (e_s, l_s, total_s) = crit.map_or((0.0, 0.0, 0.0), |s| (s.e_s, s.l_s, s.total_s));
    let critical_station = crit.map(|s| s.id.clone());
    Ok(AbandonPlan {
        heel_rad,
        trim_rad,
        params: *p,
        persons: loads.iter().map(|l| l.persons()).sum(),
        places: places.iter().sum(),
        places_left: left.iter().sum(),
        places_short: short,
        lost_craft: craft
            .iter()
            .filter(|c| c.lost.is_some())
            .map(|c| c.id.clone())
            .collect(),
        per_station,
        craft,
        e_s,
        l_s,
        total_s,
        critical_station,
        limit_s: SOLAS_LIMIT_S,
        within_limit: short <= 0.0 && total_s <= SOLAS_LIMIT_S,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;
    use crate::ship::layout::{Area, Deck, Poi, PoiKind};
    use crate::ship::muster::{AssemblyStation, SurvivalCraft};

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Vec2> {
        vec![
            Vec2::new(x0, y0),
            Vec2::new(x1, y0),
            Vec2::new(x1, y1),
            Vec2::new(x0, y1),
        ]
    }

    /// A 100 m × 20 m deck at z = 15 m; `cabins` two-berth cabins; stations of 30 m ×
    /// 10 m; `boats` lifeboats of 150 on each side of each station, davit heads at z.
    fn ship(stations: usize, cabins: usize, boats: usize, davit_z: f64) -> (Ship, Muster) {
        let mut pois = Vec::new();
        for k in 0..cabins {
            let x = -49.0 + (k % 95) as f64;
            pois.push(Poi {
                id: format!("c{k}"),
                kind: PoiKind::Cabin,
                polygon: rect(x, 8.0, x + 0.9, 9.0),
                berths: 2,
                capacity: 0,
            });
        }
        let deck = Deck {
            id: "d".into(),
            name: String::new(),
            z: 15.0,
            walkable: vec![Area {
                outer: rect(-50.0, -10.0, 50.0, 10.0),
                holes: Vec::new(),
                surface: Default::default(),
            }],
            obstacles: Vec::new(),
            exits: Vec::new(),
            pois,
            handrails: Vec::new(),
        };
        let mut m = Muster::default();
        for s in 0..stations {
            let x0 = -50.0 + 33.0 * s as f64;
            m.stations.push(AssemblyStation {
                id: format!("s{s}"),
                name: String::new(),
                deck: "d".into(),
                polygon: rect(x0, -5.0, x0 + 30.0, 5.0),
                capacity: None,
                assigned: Vec::new(),
            });
            for b in 0..boats {
                for sy in [1.0, -1.0] {
                    m.craft.push(SurvivalCraft {
                        id: format!("b{s}-{b}-{sy}"),
                        kind: CraftKind::Lifeboat,
                        capacity: 150,
                        station: format!("s{s}"),
                        deck: "d".into(),
                        at: Vec2::new(x0 + 5.0 + 5.0 * b as f64, 10.0 * sy),
                        davit_z,
                        rate_per_min: None,
                    });
                }
            }
        }
        for k in 0..cabins {
            m.stations[k * stations / cabins.max(1)]
                .assigned
                .push(format!("c{k}"));
        }
        let ship = Ship {
            name: "test".into(),
            decks: vec![deck],
            stairs: Vec::new(),
            vertical_zones: Vec::new(),
            subdivision: None,
            muster: Some(m.clone()),
        };
        (ship, m)
    }

    #[test]
    fn lowering_at_20_m_is_0_8_m_per_s_and_25_s() {
        assert!((lowering_speed(20.0) - 0.8).abs() < 1e-12);
        assert!((20.0 / lowering_speed(20.0) - 25.0).abs() < 1e-9);
    }

    #[test]
    fn a_full_boat_boards_in_150_over_r_minutes_and_lowers_from_its_davit() {
        // one station, one boat a side, 300 aboard (150 two-berth cabins): 150 a boat
        let (s, m) = ship(1, 150, 1, 20.0);
        let p = Params::default();
        let a = plan(&s, &m, 0.0, 0.0).unwrap();
        assert_eq!(a.persons, 300);
        assert_eq!(a.places, 300);
        let c = &a.craft[0];
        let r = LIFEBOAT_BOARDING_PER_MIN;
        assert!((c.persons - 150.0).abs() < 1e-9);
        assert!((c.e_s - 150.0 / r * 60.0).abs() < 1e-9, "{}", c.e_s);
        // H = 20 m: 25 s lowering, plus release and clearing
        let l = 25.0 + p.lifeboat_release_s + p.lifeboat_clearing_s;
        assert!((c.l_s - l).abs() < 1e-9, "{}", c.l_s);
        assert!((a.total_s - (c.e_s + l)).abs() < 1e-9);
        assert!(c.full_boarding_s <= LSA_BOARDING_LIMIT_S);
        assert!(a.within_limit);
        assert_eq!(a.places_short, 0.0);
    }

    #[test]
    fn list_of_22_deg_to_port_loses_the_starboard_boats() {
        // 1,200 persons, 8 × 150 boats (four stations, one boat a side each)
        let (s, m) = ship(4, 600, 1, 20.0);
        let a = plan(&s, &m, -22f64.to_radians(), 0.0).unwrap();
        assert_eq!(a.persons, 1200);
        assert_eq!(a.places, 1200);
        assert_eq!(a.places_left, 600);
        assert!((a.places_short - 600.0).abs() < 1e-9);
        assert_eq!(a.lost_craft.len(), 4);
        assert!(
            a.craft
                .iter()
                .all(|c| (c.lost.is_some()) == (c.side == Some(Side::Starboard)))
        );
        assert!(!a.within_limit);
        // port boats full; the low side's fall is shorter: z cos φ − |y| sin φ
        let port = a.craft.iter().find(|c| c.lost.is_none()).unwrap();
        assert!((port.persons - 150.0).abs() < 1e-9);
        let phi = 22f64.to_radians();
        assert!((port.h_m - (20.0 * phi.cos() - 10.0 * phi.sin())).abs() < 1e-9);
        // within the design list nothing is lost
        let b = plan(&s, &m, -19f64.to_radians(), 0.0).unwrap();
        assert!(b.lost_craft.is_empty());
        assert_eq!(b.places_short, 0.0);
    }

    #[test]
    fn overflow_goes_to_the_nearest_station_with_room() {
        // two stations with a boat a side; 150 persons at station 0, 0 at station 1
        let (mut s, mut m) = ship(2, 75, 1, 20.0);
        for st in &mut m.stations {
            st.assigned.clear();
        }
        m.stations[0].assigned = (0..75).map(|k| format!("c{k}")).collect();
        s.muster = Some(m.clone());
        let a = plan(&s, &m, 25f64.to_radians(), 0.0).unwrap();
        // heel to starboard: the port boats are lost; 150 for station 0's 150 places left
        assert_eq!(a.places_left, 300);
        assert!((a.per_station[0].embarking - 150.0).abs() < 1e-9);
        assert_eq!(a.places_short, 0.0);
        // station 0 without a boat left: all its people go to station 1
        m.craft.retain(|c| !(c.station == "s0" && c.at.y < 0.0));
        s.muster = Some(m.clone());
        let b = plan(&s, &m, 25f64.to_radians(), 0.0).unwrap();
        assert_eq!(b.per_station[0].places_left, 0);
        assert!((b.per_station[0].sent_elsewhere - 150.0).abs() < 1e-9);
        assert!((b.per_station[1].embarking - 150.0).abs() < 1e-9);
    }

    #[test]
    fn trim_past_10_deg_loses_every_craft() {
        let (s, m) = ship(2, 100, 1, 20.0);
        let a = plan(&s, &m, 0.0, 11f64.to_radians()).unwrap();
        assert_eq!(a.places_left, 0);
        assert!((a.places_short - 200.0).abs() < 1e-9);
        assert!(
            plan(&s, &m, 0.0, 9f64.to_radians())
                .unwrap()
                .lost_craft
                .is_empty()
        );
    }

    #[test]
    fn mes_embarks_at_its_chute_rate_after_deployment() {
        let (s, mut m) = ship(1, 100, 1, 12.0);
        for c in &mut m.craft {
            c.kind = CraftKind::Mes;
            c.capacity = 200;
            c.rate_per_min = Some(30.0);
        }
        let a = plan(&s, &m, 0.0, 0.0).unwrap();
        let p = Params::default();
        // 200 persons on 400 places: 100 a chute at 30 a minute = 200 s
        let c = &a.craft[0];
        assert!((c.e_s - 200.0).abs() < 1e-9);
        assert!((c.l_s - (p.mes_deploy_s + p.mes_clearing_s)).abs() < 1e-9);
    }

    #[test]
    fn bad_attitude_is_an_error_not_a_panic() {
        let (s, m) = ship(1, 10, 1, 20.0);
        assert!(plan(&s, &m, f64::NAN, 0.0).is_err());
        assert!(plan(&s, &m, 0.0, 2.0).is_err());
        let mut zero = m.clone();
        zero.craft[0].rate_per_min = Some(0.0);
        let e = plan(&s, &zero, 0.0, 0.0).unwrap_err();
        assert!(e.starts_with("muster.craft[0].rate_per_min"), "{e}");
    }
}
