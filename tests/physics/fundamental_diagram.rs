//! The fundamental diagram of the crowd model, measured as pedestrian research measures
//! it: a periodic corridor 3 m wide (Zhang et al. 2011 used 1.8–3.0 m) with the model's
//! own social forces, global densities 0.5–5 p/m², measuring areas 2 m long, classic and
//! Voronoi density, speed against Weidmann 1993.

use shipevac::analysis::fundamental::{
    FdBin, FdSample, bin_speeds, fundamental_svg, measure_corridor, weidmann_speed,
};
use shipevac::crowd::corridor::{CorridorSpec, run_corridor};
use shipevac::crowd::{SimSettings, SocialForceParams};

const LENGTH: f64 = 16.0;
const WIDTH: f64 = 3.0;

fn samples(density: f64, seed: u64) -> Vec<FdSample> {
    let spec = CorridorSpec {
        length: LENGTH,
        width: WIDTH,
        people: (density * LENGTH * WIDTH).round() as usize,
        // Weidmann's free speed 1.34 m/s as the mean desired speed.
        v0: [1.14, 1.54],
        // The time step every scenario runs at.
        dt: SimSettings::default().dt,
        seed,
    };
    let frames = run_corridor(&params(), &spec, 40.0, 40.0, 0.1);
    measure_corridor(&frames, LENGTH, WIDTH, 2.0, 10, 5)
}

/// The model's parameters; `SHIPEVAC_FD_PARAMS` (JSON, e.g. `{"behind_weight": 0.7}`)
/// overrides some of them, to measure a calibration's candidate with this same corridor.
fn params() -> SocialForceParams {
    std::env::var("SHIPEVAC_FD_PARAMS").map_or_else(
        |_| SocialForceParams::default(),
        |json| serde_json::from_str(&json).expect("SHIPEVAC_FD_PARAMS: social-force params"),
    )
}

#[test]
fn speed_follows_weidmann_from_free_flow_to_jam() {
    let densities = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0];
    let all: Vec<FdSample> = std::thread::scope(|s| {
        let hs: Vec<_> = densities
            .iter()
            .enumerate()
            .map(|(k, &d)| s.spawn(move || samples(d, 1000 + k as u64)))
            .collect();
        hs.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    let classic = bin_speeds(
        all.iter().map(|s| (s.classic_density, s.classic_speed)),
        &densities,
        0.5,
    );
    let voronoi = bin_speeds(
        all.iter().map(|s| (s.voronoi_density, s.voronoi_speed)),
        &densities,
        0.5,
    );
    println!("bin   | classic ρ  v     n   | Voronoi ρ  v     n   | Weidmann | ratio V/W");
    for &c in &densities {
        let f = |b: &[FdBin]| b.iter().find(|b| b.centre == c).copied();
        let (cl, vo) = (f(&classic), f(&voronoi));
        let show = |b: Option<FdBin>| {
            b.map_or("   —      —     —  ".to_string(), |b| {
                format!("{:5.2} {:5.2} {:5}", b.density, b.speed, b.samples)
            })
        };
        let w = weidmann_speed(c);
        println!(
            "{c:4.1}  | {} | {} | {w:5.2}    | {}",
            show(cl),
            show(vo),
            vo.map_or("—".into(), |b| format!(
                "{:.2}",
                b.speed / weidmann_speed(b.density)
            ))
        );
    }
    // ±15 % of Weidmann at the bin's mean density on both branches up to 4.5 p/m²; at
    // 5 p/m² (Weidmann 0.04 m/s) within 0.05 m/s, and nobody walks backwards.
    for bins in [&classic, &voronoi] {
        assert_eq!(bins.len(), densities.len(), "every density bin measured");
        for b in bins.iter() {
            let w = weidmann_speed(b.density);
            if b.centre <= 4.5 {
                assert!(
                    (b.speed / w - 1.0).abs() <= 0.15,
                    "at {:.2} p/m² speed {:.3} m/s, Weidmann {w:.3}",
                    b.density,
                    b.speed
                );
            } else {
                assert!(
                    b.speed >= 0.0 && (b.speed - w).abs() <= 0.05,
                    "at {:.2} p/m² speed {:.3} m/s, Weidmann {w:.3}",
                    b.density,
                    b.speed
                );
            }
        }
    }
    if let Ok(p) = std::env::var("SHIPEVAC_FIGURE") {
        std::fs::write(
            p,
            fundamental_svg("Periodic corridor 16 m × 3 m", &classic, &voronoi),
        )
        .unwrap();
    }
}
