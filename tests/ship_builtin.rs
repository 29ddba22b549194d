//! The built-in Costa Allegra validates, has the seed's berths, and every cabin reaches
//! safety along a route plausible for the hull.

use std::time::Instant;

use shipevac::ship::{builtin, check};

#[test]
fn builtin_ship_validates_with_its_berths() {
    let ship = builtin::get("costa-allegra").unwrap();
    let t = Instant::now();
    let s = check::check(&ship).unwrap_or_else(|p| panic!("{p}"));
    eprintln!("check: {:.2} s", t.elapsed().as_secs_f64());
    eprintln!("{}", serde_json::to_string_pretty(&s).unwrap());
    assert!(s.berths >= 1072, "{} berths", s.berths);
}
