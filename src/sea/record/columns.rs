//! The quantities a record may hold and the header names (with units) that give them.

use std::f64::consts::PI;

/// The quantities a record may hold, in `MotionSample` order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Q {
    Roll,
    RollRate,
    RollAcc,
    Pitch,
    PitchRate,
    PitchAcc,
    Heave,
    HeaveRate,
    HeaveAcc,
    SurgeAcc,
    SwayAcc,
}

pub(super) const QS: [Q; 11] = [
    Q::Roll,
    Q::RollRate,
    Q::RollAcc,
    Q::Pitch,
    Q::PitchRate,
    Q::PitchAcc,
    Q::Heave,
    Q::HeaveRate,
    Q::HeaveAcc,
    Q::SurgeAcc,
    Q::SwayAcc,
];

impl Q {
    pub(super) fn name(self) -> &'static str {
        match self {
            Q::Roll => "roll",
            Q::RollRate => "roll_rate",
            Q::RollAcc => "roll_acc",
            Q::Pitch => "pitch",
            Q::PitchRate => "pitch_rate",
            Q::PitchAcc => "pitch_acc",
            Q::Heave => "heave",
            Q::HeaveRate => "heave_rate",
            Q::HeaveAcc => "heave_acc",
            Q::SurgeAcc => "surge_acc",
            Q::SwayAcc => "sway_acc",
        }
    }

    pub(super) fn index(self) -> usize {
        QS.iter().position(|q| *q == self).unwrap_or(0)
    }

    /// Smallest change the spike filter acts on, SI (below an MRU's resolution, so a
    /// quantised steady record is not "spiky").
    pub(super) fn spike_floor(self) -> f64 {
        match self {
            Q::Heave | Q::HeaveRate | Q::HeaveAcc | Q::SurgeAcc | Q::SwayAcc => 0.02,
            _ => 0.2 * PI / 180.0,
        }
    }

    /// Derivative of this quantity, and what it is the derivative of.
    pub(super) fn rate(self) -> Option<Q> {
        match self {
            Q::Roll => Some(Q::RollRate),
            Q::Pitch => Some(Q::PitchRate),
            Q::Heave => Some(Q::HeaveRate),
            _ => None,
        }
    }

    pub(super) fn acc(self) -> Option<Q> {
        match self {
            Q::Roll => Some(Q::RollAcc),
            Q::Pitch => Some(Q::PitchAcc),
            Q::Heave => Some(Q::HeaveAcc),
            _ => None,
        }
    }
}

/// A header cell: the quantity and its scale to SI, or the time column.
pub(super) enum Column {
    Time,
    Value(Q, f64),
}

pub(super) const DEG: f64 = PI / 180.0;

/// Header names: the SI name as `shipevac motion --csv` writes it, with an optional unit
/// suffix (`roll_deg`, `roll_rate_deg_s`, `heave_m`, …).
pub(super) fn column(name: &str) -> Option<Column> {
    let n = name.trim().to_ascii_lowercase();
    if matches!(n.as_str(), "t" | "t_s" | "time" | "time_s") {
        return Some(Column::Time);
    }
    for q in QS {
        let base = q.name();
        let Some(unit) = n.strip_prefix(base) else {
            continue;
        };
        let angle = matches!(q, Q::Roll | Q::Pitch | Q::RollRate | Q::PitchRate)
            || matches!(q, Q::RollAcc | Q::PitchAcc);
        let scale = match (unit, angle) {
            ("", _) => 1.0,
            ("_rad" | "_rad_s" | "_rad_s2", true) => 1.0,
            ("_deg" | "_deg_s" | "_deg_s2", true) => DEG,
            ("_m" | "_m_s" | "_m_s2", false) => 1.0,
            _ => continue,
        };
        // The unit must fit the quantity's order (deg for roll, deg_s for its rate, …).
        let order = match q {
            Q::Roll | Q::Pitch | Q::Heave => "",
            Q::RollRate | Q::PitchRate | Q::HeaveRate => "_s",
            _ => "_s2",
        };
        if !unit.is_empty() && !unit.ends_with(order) || (order.is_empty() && unit.contains("_s")) {
            continue;
        }
        return Some(Column::Value(q, scale));
    }
    None
}

pub(super) const KNOWN: &str = "t (s), roll / pitch (rad, or roll_deg …), heave (m), their _rate and _acc, \
surge_acc, sway_acc (m/s²)";
