//! The hazard map of a sinking ship as an SVG: the evacuated share and the people
//! isolated by the list over the initial heel × the heel rate (the map Kim, Kim & Han
//! 2020 draw for the Sewol), one panel per sea state and ship handling.

use std::fmt::Write;

/// One cell of the map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HazardCell {
    pub initial_heel_deg: f64,
    pub heel_rate_deg_per_min: f64,
    /// Mean share of people evacuated [%].
    pub evacuated_pct: f64,
    /// Mean people isolated by the list per run.
    pub isolated_mean: f64,
    /// Share of runs with everyone out [%].
    pub all_out_pct: f64,
}

/// Colour of an evacuated share [%]: green when everyone is out, through yellow (90 %)
/// and orange (50 %) to dark red at nobody (ColorBrewer RdYlGn stops).
pub fn share_colour(pct: f64) -> String {
    const STOPS: [(f64, [f64; 3]); 4] = [
        (0.0, [165.0, 0.0, 38.0]),
        (50.0, [244.0, 109.0, 67.0]),
        (90.0, [254.0, 224.0, 139.0]),
        (100.0, [26.0, 152.0, 80.0]),
    ];
    let p = pct.clamp(0.0, 100.0);
    let k = STOPS.iter().rposition(|s| s.0 <= p).unwrap_or(0).min(2);
    let ((a, ca), (b, cb)) = (STOPS[k], STOPS[k + 1]);
    let s = (p - a) / (b - a);
    let c: Vec<u8> = (0..3)
        .map(|i| (ca[i] + s * (cb[i] - ca[i])).round() as u8)
        .collect();
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Panels side by side, each a title and its cells (rows: initial heel, ascending
/// downwards; columns: heel rate, ascending to the right). Each cell shows the mean
/// share evacuated and, when any, the isolated people per run.
pub fn hazard_svg(title: &str, panels: &[(String, Vec<HazardCell>)]) -> String {
    let (cw, ch, margin, left) = (64.0, 40.0, 30.0, 70.0);
    let axis = |cells: &[HazardCell], f: fn(&HazardCell) -> f64| {
        let mut v: Vec<f64> = cells.iter().map(f).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let sizes: Vec<(Vec<f64>, Vec<f64>)> = panels
        .iter()
        .map(|(_, c)| {
            (
                axis(c, |c| c.initial_heel_deg),
                axis(c, |c| c.heel_rate_deg_per_min),
            )
        })
        .collect();
    let pw = |k: usize| sizes[k].1.len() as f64 * cw;
    let rows = sizes.iter().map(|s| s.0.len()).max().unwrap_or(0) as f64;
    // Wide enough for the title and the note under the map.
    let width = (left + (0..panels.len()).map(|k| pw(k) + margin).sum::<f64>() + margin).max(660.0);
    let height = 60.0 + rows * ch + 60.0;
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" font-family="sans-serif" font-size="12"><rect width="100%" height="100%" fill="white"/><text x="{margin}" y="20" font-size="15">{title}</text>"#
    );
    let mut x0 = left;
    for (k, (name, cells)) in panels.iter().enumerate() {
        let (heels, rates) = &sizes[k];
        let y0 = 60.0;
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{name}</text>"#,
            x0 + pw(k) / 2.0,
            y0 - 22.0
        );
        for (j, r) in rates.iter().enumerate() {
            let _ = write!(
                s,
                r##"<text x="{}" y="{}" text-anchor="middle" fill="#444">{r}</text>"##,
                x0 + (j as f64 + 0.5) * cw,
                y0 - 6.0
            );
        }
        let mid = y0 + heels.len() as f64 * ch / 2.0;
        let _ = write!(
            s,
            r#"<text x="{}" y="{mid}" text-anchor="middle" transform="rotate(-90 {} {mid})">initial heel</text>"#,
            x0 - 48.0,
            x0 - 48.0
        );
        for (i, h) in heels.iter().enumerate() {
            let _ = write!(
                s,
                r##"<text x="{}" y="{}" text-anchor="end" fill="#444">{h}°</text>"##,
                x0 - 6.0,
                y0 + (i as f64 + 0.5) * ch + 4.0
            );
        }
        for c in cells {
            let (Some(i), Some(j)) = (
                heels.iter().position(|&h| h == c.initial_heel_deg),
                rates.iter().position(|&r| r == c.heel_rate_deg_per_min),
            ) else {
                continue;
            };
            let (x, y) = (x0 + j as f64 * cw, y0 + i as f64 * ch);
            let _ = write!(
                s,
                r##"<rect x="{x}" y="{y}" width="{cw}" height="{ch}" fill="{}" stroke="white"><title>initial heel {}°, {} °/min: {:.1} % evacuated, {:.1} isolated per run, everyone out in {:.0} % of runs</title></rect><text x="{}" y="{}" text-anchor="middle">{} %</text>"##,
                share_colour(c.evacuated_pct),
                c.initial_heel_deg,
                c.heel_rate_deg_per_min,
                c.evacuated_pct,
                c.isolated_mean,
                c.all_out_pct,
                x + cw / 2.0,
                y + if c.isolated_mean > 0.0 { 17.0 } else { 24.0 },
                pct(c.evacuated_pct)
            );
            if c.isolated_mean > 0.0 {
                let _ = write!(
                    s,
                    r#"<text x="{}" y="{}" text-anchor="middle" font-size="10">{:.1} isol.</text>"#,
                    x + cw / 2.0,
                    y + 31.0,
                    c.isolated_mean
                );
            }
        }
        let _ = write!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">heel rate [°/min]</text>"#,
            x0 + pw(k) / 2.0,
            y0 + heels.len() as f64 * ch + 18.0
        );
        x0 += pw(k) + margin;
    }
    let _ = write!(
        s,
        r#"<text x="{margin}" y="{}">cells: mean share evacuated per run, and people isolated by the list per run</text></svg>"#,
        height - 12.0
    );
    s
}

/// A share [%] as the map prints it: whole percent, but never "100" while someone
/// is left (99.9).
fn pct(p: f64) -> String {
    if p >= 99.95 {
        "100".into()
    } else if p >= 99.0 {
        format!("{p:.1}")
    } else {
        format!("{p:.0}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_colour_runs_from_red_through_yellow_to_green() {
        assert_eq!(share_colour(0.0), "#a50026");
        assert_eq!(share_colour(90.0), "#fee08b");
        assert_eq!(share_colour(100.0), "#1a9850");
        assert_eq!(share_colour(150.0), "#1a9850");
    }

    #[test]
    fn every_cell_is_drawn_in_its_row_and_column() {
        let cell = |h: f64, r: f64, pct: f64, iso: f64| HazardCell {
            initial_heel_deg: h,
            heel_rate_deg_per_min: r,
            evacuated_pct: pct,
            isolated_mean: iso,
            all_out_pct: 0.0,
        };
        let cells = vec![
            cell(0.0, 1.0, 100.0, 0.0),
            cell(0.0, 4.0, 96.0, 2.5),
            cell(10.0, 1.0, 99.0, 0.0),
            cell(10.0, 4.0, 70.0, 12.0),
        ];
        let svg = hazard_svg("map", &[("7 pts".into(), cells)]);
        assert_eq!(svg.matches("<rect x=").count(), 4);
        assert!(svg.contains(">70 %<") && svg.contains(">12.0 isol.<"));
        assert!(svg.contains(">100 %<") && svg.contains(">96 %<") && svg.contains(">99.0 %<"));
        assert_eq!(pct(99.92), "99.9");
        assert!(svg.contains(">10°<") && svg.contains(">4<"));
    }
}
