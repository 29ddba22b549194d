//! Progressive flooding (issue 32, first stage): the flow through an opening against
//! Torricelli's closed form, the box barge with a wing compartment open to the sea against
//! the lost-buoyancy wall-sided solution, cross-flooding of two wing tanks, conservation
//! of the floodwater and determinism. Anchors: `shared/reference/flooding-and-abandonment.md`
//! (Ruponen 2007 for the method and the orifice flow).

use shipevac::flood::{
    Attitude, BoxHull, Compartment, FloodCase, FloodHistory, FloodOutcome, FloodSettings,
    IntactShip, Motion, Opening, Side, simulate,
};
use shipevac::sea::G;
use shipevac::sea::hull::RHO_SEA;

const HULL: BoxHull = BoxHull::new(100.0, 20.0, 12.0);

/// The reference barge: L 100, B 20, D 12, T 5, KG 6.
fn barge() -> IntactShip {
    IntactShip {
        hull: HULL,
        mass_kg: RHO_SEA * 100.0 * 20.0 * 5.0,
        lcg_m: 0.0,
        tcg_m: 0.0,
        kg_m: 6.0,
    }
}

fn room(name: &str, x: (f64, f64), y: (f64, f64), z: (f64, f64), mu: f64) -> Compartment {
    Compartment {
        name: name.into(),
        x_from_m: x.0,
        x_to_m: x.1,
        y_from_m: y.0,
        y_to_m: y.1,
        z_from_m: z.0,
        z_to_m: z.1,
        permeability: mu,
    }
}

/// Time at which compartment `k` first holds `v` [m³], linear between samples.
fn time_to_volume(h: &FloodHistory, k: usize, v: f64) -> f64 {
    let s = &h.samples;
    let i = s
        .iter()
        .position(|p| p.volumes_m3[k] >= v)
        .expect("volume never reached");
    let (a, b) = (&s[i - 1], &s[i]);
    let f = (v - a.volumes_m3[k]) / (b.volumes_m3[k] - a.volumes_m3[k]);
    a.t_s + f * (b.t_s - a.t_s)
}

#[test]
fn flood_torricelli_filling_time() {
    // ship held upright at draught H: a constant outside head H over a hole at the floor
    let (s_plan, mu, area, cd, head) = (100.0, 0.9, 0.1, 0.6, 4.0);
    let hole = Opening::new("hole", 0, Side::Sea, (0.0, 0.0), area / 0.02, 0.0, 0.02);
    let case = FloodCase {
        ship: barge(),
        compartments: vec![room("tank", (-5.0, 5.0), (-5.0, 5.0), (0.0, 10.0), mu)],
        openings: vec![hole],
        initial_volumes_m3: vec![0.0],
    };
    let settings = FloodSettings {
        motion: Motion::Held(Attitude::upright(head)),
        ..FloodSettings::default()
    };
    let h = simulate(&case, &settings).unwrap();
    assert_eq!(h.outcome, FloodOutcome::Settled);
    // μ S dh/dt = Cd A √(2g (H − h)) → t(h) = 2 μ S (√H − √(H − h)) / (Cd A √(2g))
    let t_of = |lvl: f64| {
        2.0 * mu * s_plan * (head.sqrt() - (head - lvl).sqrt()) / (cd * area * (2.0 * G).sqrt())
    };
    for share in [0.5, 0.9, 0.999] {
        let got = time_to_volume(&h, 0, share * mu * s_plan * head);
        let want = t_of(share * head);
        println!("Torricelli: {share} of H at {got:.2} s, closed form {want:.2} s");
        assert!((got / want - 1.0).abs() < 0.01, "{share}: {got} vs {want}");
    }
    let end = h.samples.last().unwrap();
    println!(
        "Torricelli: settled at {:.2} s (closed form to H {:.2} s), {} steps",
        end.t_s,
        t_of(head),
        h.samples.len()
    );
    assert!((end.volumes_m3[0] / (mu * s_plan * head) - 1.0).abs() < 1e-4);
}

/// The barge with the starboard wing compartment amidships open to the sea at its bottom.
fn barge_breach() -> FloodCase {
    FloodCase {
        ship: barge(),
        compartments: vec![room("wing", (-10.0, 10.0), (-10.0, 0.0), (0.0, 12.0), 0.95)],
        openings: vec![Opening::new(
            "breach",
            0,
            Side::Sea,
            (0.0, -5.0),
            5.0,
            0.0,
            0.1,
        )],
        initial_volumes_m3: vec![0.0],
    }
}

#[test]
fn flood_box_barge_wing_compartment() {
    let h = simulate(&barge_breach(), &FloodSettings::default()).unwrap();
    assert_eq!(h.outcome, FloodOutcome::Settled);
    let end = h.samples.last().unwrap();
    // reference (lost buoyancy, wall-sided), flooding-and-abandonment.md
    let (l_, b_, t, kg): (f64, f64, f64, f64) = (100.0, 20.0, 5.0, 6.0);
    let (l, b, mu, ybar): (f64, f64, f64, f64) = (20.0, 10.0, 0.95, -5.0); // compartment centroid to starboard
    let lost = mu * l * b;
    let a_dash = l_ * b_ - lost;
    let dt = lost * t / a_dash;
    let y_f = -lost * ybar / a_dash;
    let it = l_ * b_.powi(3) / 12.0
        - mu * (l * b.powi(3) / 12.0 + l * b * ybar * ybar)
        - a_dash * y_f * y_f;
    let bm = it / (l_ * b_ * t);
    let gm = (t + dt) / 2.0 + bm - kg;
    // |y_F| = tan φ (GM' + ½ BM' tan² φ), by bisection on tan φ
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if m * (gm + 0.5 * bm * m * m) < y_f.abs() {
            lo = m;
        } else {
            hi = m;
        }
    }
    let tan_phi = 0.5 * (lo + hi);
    let phi = tan_phi.atan();
    let draught = t + dt + y_f.abs() * tan_phi;
    println!(
        "barge: δT {dt:.4} m, GM' {gm:.4} m; heel {:.4}° (formula {:.4}°), draught at midships {:.5} m (formula {draught:.5} m), trim {:.2e} rad, settled at {:.0} s after {} steps",
        end.heel_rad.to_degrees(),
        phi.to_degrees(),
        end.draught_m,
        end.trim_rad,
        end.t_s,
        h.samples.len()
    );
    assert!((dt - 0.525).abs() < 5e-4 && (phi.to_degrees() - 10.4).abs() < 0.05);
    assert!(end.heel_rad > 0.0, "starboard compartment: starboard down");
    let (e_heel, e_draught) = (end.heel_rad / phi - 1.0, end.draught_m / draught - 1.0);
    println!("barge: relative differences heel {e_heel:.1e}, draught {e_draught:.1e}");
    assert!(e_heel.abs() < 0.02 && e_draught.abs() < 0.02);
    // the wall-sided formulas are exact for this box before deck-edge immersion, and the
    // added-weight equilibrium with the free surface at the sea's equals lost buoyancy
    assert!(e_heel.abs() < 1e-4 && e_draught.abs() < 1e-4);
    assert!(end.trim_rad.abs() < 1e-9);
}

#[test]
fn flood_cross_flooding_equalises() {
    // two equal wing tanks joined by a duct; the starboard one starts with water
    let tanks = vec![
        room("starboard", (-10.0, 10.0), (-10.0, -6.0), (0.0, 4.0), 0.95),
        room("port", (-10.0, 10.0), (6.0, 10.0), (0.0, 4.0), 0.95),
    ];
    let duct = Opening::new("duct", 0, Side::Compartment(1), (0.0, 0.0), 1.0, 0.0, 0.3);
    let case = FloodCase {
        ship: barge(),
        compartments: tanks,
        openings: vec![duct],
        initial_volumes_m3: vec![200.0, 0.0],
    };
    let h = simulate(&case, &FloodSettings::default()).unwrap();
    assert_eq!(h.outcome, FloodOutcome::Settled);
    let (start, end) = (&h.samples[0], h.samples.last().unwrap());
    let att = Attitude {
        draught_m: end.draught_m,
        heel_rad: end.heel_rad,
        trim_rad: end.trim_rad,
    };
    let levels: Vec<f64> = case
        .compartments
        .iter()
        .zip(&end.volumes_m3)
        .map(|(c, v)| c.water(&att, *v).level_m)
        .collect();
    println!(
        "cross-flooding: heel {:.3}° → {:.2e}° in {:.0} s, volumes {:?}, levels {:?}",
        start.heel_rad.to_degrees(),
        end.heel_rad.to_degrees(),
        end.t_s,
        end.volumes_m3,
        levels
    );
    assert!(start.heel_rad > 0.01);
    assert!(end.heel_rad.abs() < 1e-4, "{}", end.heel_rad);
    assert!((levels[0] - levels[1]).abs() < 1e-5);
    assert!((end.volumes_m3[0] - end.volumes_m3[1]).abs() < 1e-3);
    let total: f64 = end.volumes_m3.iter().sum();
    assert!((total / 200.0 - 1.0).abs() < 1e-12);
}

#[test]
fn flood_water_conserved_and_deterministic() {
    let case = barge_breach();
    let h = simulate(&case, &FloodSettings::default()).unwrap();
    let mut worst = 0.0_f64;
    for s in &h.samples[1..] {
        // Σ V − Σ V₀ = ∫ net inflow from the sea
        let gained: f64 =
            s.volumes_m3.iter().sum::<f64>() - case.initial_volumes_m3.iter().sum::<f64>();
        worst = worst.max((gained - s.sea_inflow_m3).abs() / s.sea_inflow_m3);
    }
    println!(
        "water balance: worst relative error {worst:.2e} over {} steps",
        h.samples.len()
    );
    assert!(worst < 1e-6);
    assert_eq!(h, simulate(&case, &FloodSettings::default()).unwrap());
}

#[test]
fn flood_sinks_by_the_head() {
    // the forward 60 % of the hull, permeability 1, breached: the 40 m left aft holds
    // 9,600 m³ of buoyancy against 10,000 m³ of ship
    // KG 4 m: the full-breadth free surface must not capsize her first
    let case = FloodCase {
        ship: IntactShip {
            kg_m: 4.0,
            ..barge()
        },
        compartments: vec![room("fore", (-10.0, 50.0), (-10.0, 10.0), (0.0, 12.0), 1.0)],
        openings: vec![Opening::new(
            "breach",
            0,
            Side::Sea,
            (20.0, 0.0),
            2.0,
            0.0,
            0.5,
        )],
        initial_volumes_m3: vec![0.0],
    };
    let h = simulate(&case, &FloodSettings::default()).unwrap();
    let end = h.samples.last().unwrap();
    println!(
        "sinking: {:?} after {} steps, last trim {:.2}°, draught {:.2} m",
        h.outcome,
        h.samples.len(),
        end.trim_rad.to_degrees(),
        end.draught_m
    );
    assert!(
        matches!(h.outcome, FloodOutcome::Sinking { .. }),
        "{:?}",
        h.outcome
    );
    assert!(end.trim_rad > 0.0, "bow down");
}

#[test]
fn flood_capsizes_with_a_long_wing_compartment() {
    // the starboard wing compartment 60 m long: the lost-buoyancy wall-sided heel would be
    // about 36°, past the deck edge, where the righting arm is gone
    let case = FloodCase {
        compartments: vec![room("wing", (-30.0, 30.0), (-10.0, 0.0), (0.0, 12.0), 0.95)],
        ..barge_breach()
    };
    let h = simulate(&case, &FloodSettings::default()).unwrap();
    let end = h.samples.last().unwrap();
    println!(
        "capsize: {:?} after {} steps, last heel {:.1}°",
        h.outcome,
        h.samples.len(),
        end.heel_rad.to_degrees()
    );
    match h.outcome {
        FloodOutcome::Capsize { heel_rad, .. } => {
            assert!(heel_rad > 0.0 && heel_rad == end.heel_rad)
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn flood_invalid_input_names_the_field() {
    let mut case = barge_breach();
    case.openings[0].width_m = -1.0;
    let e = simulate(&case, &FloodSettings::default()).unwrap_err();
    assert_eq!(e.field(), Some("openings[0].width_m"), "{e}");
    let mut case = barge_breach();
    case.initial_volumes_m3 = vec![1e9];
    let e = simulate(&case, &FloodSettings::default()).unwrap_err();
    assert_eq!(e.field(), Some("initial_volumes_m3[0]"), "{e}");
}

#[test]
fn flood_door_gives_way_at_its_head() {
    // hull held at draught H: the tank fills by Torricelli through its floor; a closed
    // door to a dry neighbour, sill at the floor, gives way when the tank's level reaches
    // its collapse head hc, at t(hc) = 2 μ S (√H − √(H − hc)) / (Cd A √(2g)); then the
    // neighbour floods too
    let (s_plan, mu, area, cd, head, hc) = (100.0, 0.9, 0.1, 0.6, 4.0, 1.5);
    let hole = Opening::new("hole", 0, Side::Sea, (0.0, 0.0), area / 0.02, 0.0, 0.02);
    let door = Opening {
        open: false,
        collapse_head_m: Some(hc),
        ..Opening::new("door", 0, Side::Compartment(1), (5.0, 0.0), 1.0, 0.0, 2.0)
    };
    let case = FloodCase {
        ship: barge(),
        compartments: vec![
            room("tank", (-5.0, 5.0), (-5.0, 5.0), (0.0, 10.0), mu),
            room("next", (5.0, 15.0), (-5.0, 5.0), (0.0, 10.0), mu),
        ],
        openings: vec![hole, door],
        initial_volumes_m3: vec![0.0, 0.0],
    };
    let settings = FloodSettings {
        motion: Motion::Held(Attitude::upright(head)),
        ..FloodSettings::default()
    };
    let h = simulate(&case, &settings).unwrap();
    assert_eq!(h.outcome, FloodOutcome::Settled);
    assert_eq!(h.collapses.len(), 1, "{:?}", h.collapses);
    let want =
        2.0 * mu * s_plan * (head.sqrt() - (head - hc).sqrt()) / (cd * area * (2.0 * G).sqrt());
    let got = h.collapses[0].t_s;
    println!("door gave way at {got:.2} s, closed form {want:.2} s");
    assert!((got / want - 1.0).abs() < 0.01, "{got} vs {want}");
    // before it gave way the neighbour was dry; at the end both stand at the sea's level
    let before = h.samples.iter().filter(|s| s.t_s < got);
    assert!(before.into_iter().all(|s| s.volumes_m3[1] == 0.0));
    let end = h.samples.last().unwrap();
    for v in &end.volumes_m3 {
        assert!((v / (mu * s_plan * head) - 1.0).abs() < 1e-3, "{v}");
    }
    // a door that holds (no collapse head) keeps the neighbour dry
    let mut holding = case.clone();
    holding.openings[1].collapse_head_m = None;
    let h = simulate(&holding, &settings).unwrap();
    assert!(h.collapses.is_empty() && h.samples.last().unwrap().volumes_m3[1] == 0.0);
}
