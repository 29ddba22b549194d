//! The polar diagram of one sea state, as operator-guidance polar plots show it (IMO
//! MSC.1/Circ.1228): the bow up, the wave heading off the bow as the angle (0° head
//! seas at the top, 90° beam seas from starboard to the right, 180° following seas at
//! the bottom), and one curve per speed whose radius is the 95th-percentile evacuation
//! time, inside a shaded band of its 95 % interval. Smaller is better: the curve
//! nearest the centre is the fastest speed at that heading.
//!
//! A pure function returning SVG text; the CLI writes it to a file.

use std::fmt::Write;

use crate::analysis::ci::Ci;

const COLOURS: [&str; 8] = [
    "#1b9e77", "#d95f02", "#7570b3", "#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666",
];

/// One grid point of the diagram.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolarPoint {
    pub speed_kn: f64,
    pub heading_deg: f64,
    pub p95_s: f64,
    pub p95_ci95: Ci,
}

/// A step of 1, 2 or 5 × 10^k giving about `n` intervals over `span`.
fn nice_step(span: f64, n: f64) -> f64 {
    let raw = (span / n).max(1e-9);
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag)
}

/// The polar diagram as SVG: `title` on top, the points of one sea state.
pub fn polar_svg(title: &str, points: &[PolarPoint]) -> String {
    let (w, h) = (560.0, 600.0);
    let (cx, cy, r_max) = (190.0, 320.0, 240.0);
    let finite = |x: f64| x.is_finite().then_some(x);
    let lows = points
        .iter()
        .filter_map(|p| p.p95_ci95[0].or(finite(p.p95_s)));
    let highs = points
        .iter()
        .filter_map(|p| p.p95_ci95[1].or(finite(p.p95_s)));
    let lo = lows.fold(f64::INFINITY, f64::min);
    let hi = highs.fold(f64::NEG_INFINITY, f64::max);
    let mut s = String::new();
    let _ = write!(
        s,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/><text x="20" y="24" font-size="15">{title}</text><text x="20" y="42" fill="#555">radius: p95 evacuation time [s]; band: its 95 % interval; angle: waves off the bow</text>"##
    );
    if !(lo.is_finite() && hi.is_finite()) {
        s.push_str(r#"<text x="20" y="80">no runs with everybody out</text></svg>"#);
        return s;
    }
    // The inner ring is a round time below the fastest, so differences show.
    let step = nice_step((hi - lo).max(1.0), 4.0);
    let t0 = ((lo - 0.5 * step) / step).floor() * step;
    let t1 = (hi / step).ceil() * step;
    let radius = |t: f64| 20.0 + (r_max - 20.0) * ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
    let xy = |t: f64, deg: f64| {
        let a = deg.to_radians();
        let r = radius(t);
        (cx + r * a.sin(), cy - r * a.cos())
    };
    // Rings and spokes (0–180°, starboard side). Ring times are written on the stern
    // side of the axis, clear of the bow marker and the 0° label.
    let mut t = t0;
    while t <= t1 + 1e-9 {
        let r = radius(t);
        let _ = write!(
            s,
            r##"<path d="M {cx} {:.1} A {r:.1} {r:.1} 0 0 1 {cx} {:.1}" fill="none" stroke="#ccc"/><text x="{:.1}" y="{:.1}" fill="#777" text-anchor="end">{t:.0} s</text>"##,
            cy - r,
            cy + r,
            cx - 4.0,
            cy + r + 4.0
        );
        t += step;
    }
    for deg in (0..=180).step_by(30) {
        let (x, y) = xy(t1, f64::from(deg));
        // Heading labels just outside the outer ring (its time label sits inside).
        let a = f64::from(deg).to_radians();
        let (lx, ly) = (cx + (r_max + 16.0) * a.sin(), cy - (r_max + 16.0) * a.cos());
        let _ = write!(
            s,
            r##"<line x1="{cx}" y1="{cy}" x2="{x:.1}" y2="{y:.1}" stroke="#ddd"/><text x="{lx:.1}" y="{:.1}" text-anchor="middle" fill="#555">{deg}°</text>"##,
            ly + 4.0
        );
    }
    let _ = write!(
        s,
        r##"<path d="M {cx} {:.1} l -6 14 l 12 0 z" fill="#333"/><text x="{:.1}" y="{:.1}" fill="#333">bow</text>"##,
        cy - 14.0,
        cx - 34.0,
        cy - 2.0
    );
    let mut speeds: Vec<f64> = points.iter().map(|p| p.speed_kn).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    for (k, &v) in speeds.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        let mut pts: Vec<&PolarPoint> = points
            .iter()
            .filter(|p| p.speed_kn == v && p.p95_s.is_finite())
            .collect();
        pts.sort_by(|a, b| a.heading_deg.total_cmp(&b.heading_deg));
        if pts.is_empty() {
            continue;
        }
        let path = |f: &dyn Fn(&PolarPoint) -> f64, rev: bool| {
            let mut v: Vec<String> = pts
                .iter()
                .map(|p| {
                    let (x, y) = xy(f(p), p.heading_deg);
                    format!("{x:.1},{y:.1}")
                })
                .collect();
            if rev {
                v.reverse();
            }
            v.join(" ")
        };
        let band = format!(
            "{} {}",
            path(&|p| p.p95_ci95[0].unwrap_or(p.p95_s), false),
            path(&|p| p.p95_ci95[1].unwrap_or(p.p95_s), true)
        );
        let _ = write!(
            s,
            r#"<polygon points="{band}" fill="{c}" fill-opacity="0.18" stroke="none"/><polyline points="{}" fill="none" stroke="{c}" stroke-width="2"/>"#,
            path(&|p| p.p95_s, false)
        );
        for p in &pts {
            let (x, y) = xy(p.p95_s, p.heading_deg);
            let _ = write!(
                s,
                r#"<circle cx="{x:.1}" cy="{y:.1}" r="3" fill="{c}"><title>{v} kn, {}°: p95 {:.0} s</title></circle>"#,
                p.heading_deg, p.p95_s
            );
        }
        let ly = 80.0 + 20.0 * k as f64;
        let _ = write!(
            s,
            r#"<rect x="460" y="{:.0}" width="14" height="10" fill="{c}"/><text x="480" y="{ly:.0}">{v} kn</text>"#,
            ly - 9.0
        );
    }
    s.push_str("</svg>");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_curve_and_band_per_speed_and_a_label_per_30_degrees() {
        let pts: Vec<PolarPoint> = [10.0, 15.0]
            .iter()
            .flat_map(|&v| {
                (0..=6).map(move |k| PolarPoint {
                    speed_kn: v,
                    heading_deg: f64::from(k * 30),
                    p95_s: 100.0 + v + f64::from(k),
                    p95_ci95: [Some(95.0 + v), if k == 3 { None } else { Some(110.0 + v) }],
                })
            })
            .collect();
        let svg = polar_svg("7 points", &pts);
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>"));
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert_eq!(svg.matches("<polygon").count(), 2);
        assert!(svg.contains(">180°<") && svg.contains(">15 kn<"));
        assert!(!svg.contains("NaN"));
    }

    /// The text boxes of the chart: (left, top, right, bottom) at 12 px type, ≈ 7 px a
    /// character (a generous sans-serif width).
    fn label_boxes(svg: &str) -> Vec<(String, [f64; 4])> {
        let attr = |tag: &str, name: &str| -> Option<f64> {
            let tag = format!(" {tag}");
            let at = tag.find(&format!(" {name}=\""))? + name.len() + 3;
            tag[at..].split('"').next()?.parse().ok()
        };
        svg.split("<text ")
            .skip(1)
            .filter_map(|t| {
                let (tag, rest) = t.split_once('>')?;
                let text = rest.split("</text>").next()?.to_string();
                let (x, y) = (attr(tag, "x")?, attr(tag, "y")?);
                if tag.contains("font-size") {
                    return None; // title and caption, above the chart
                }
                let w = 7.0 * text.chars().count() as f64;
                let left = if tag.contains("\"end\"") {
                    x - w
                } else if tag.contains("\"middle\"") {
                    x - w / 2.0
                } else {
                    x
                };
                Some((text, [left, y - 10.0, left + w, y + 2.0]))
            })
            .collect()
    }

    #[test]
    fn no_two_labels_overlap() {
        let pts: Vec<PolarPoint> = (0..=6)
            .map(|k| PolarPoint {
                speed_kn: 15.0,
                heading_deg: f64::from(k * 30),
                p95_s: 80.0 + f64::from(k),
                p95_ci95: [Some(77.0), Some(126.0)],
            })
            .collect();
        let boxes = label_boxes(&polar_svg("7 points", &pts));
        assert!(boxes.iter().any(|(t, _)| t == "0°") && boxes.iter().any(|(t, _)| t == "bow"));
        for (i, (a, p)) in boxes.iter().enumerate() {
            for (b, q) in &boxes[i + 1..] {
                let apart = p[2] <= q[0] || q[2] <= p[0] || p[3] <= q[1] || q[3] <= p[1];
                assert!(apart, "{a:?} {p:?} overlaps {b:?} {q:?}");
            }
        }
    }
}
