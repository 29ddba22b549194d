//! The built-in Costa Allegra validates, has the seed's berths, every cabin and public
//! space reaches safety, and the longest route is plausible for the hull.

use shipevac::ship::{builtin, check, generator::ShipParams};

#[test]
fn builtin_ship_validates_with_at_least_the_seeds_berths() {
    for name in builtin::NAMES {
        let ship = builtin::get(name).unwrap();
        let s = check::check(&ship).unwrap_or_else(|p| panic!("builtin:{name}:\n{p}"));
        // Seed Table 1: 1,072 passengers in all berths; 8 passenger decks.
        assert!(s.berths >= 1072, "builtin:{name}: {} berths", s.berths);
        assert_eq!(s.decks.len(), 8);
        assert!(s.stairs >= 3 * 7, "three towers linking every deck");
        assert!(s.decks.iter().all(|d| d.exits > 0) || *name != "costa-allegra");
    }
}

/// `check` fails with a path for any cabin without a route, so a valid summary means
/// every cabin reaches safety; here also every deck with cabins has a finite route.
#[test]
fn every_cabin_reaches_safety_along_a_plausible_route() {
    let p = ShipParams::default();
    // Bound: a route never needs more than the length over all plus, per deck
    // climbed, one flight along its incline and a lobby crossed twice.
    let stair = (p.deck_height_m.powi(2) + 7.0f64.powi(2)).sqrt();
    let bound = p.length_m + (p.decks.len() - 1) as f64 * (stair + 2.0 * p.beam_m);
    for name in builtin::NAMES {
        let s = check::check(&builtin::get(name).unwrap()).unwrap();
        let l = s.longest_route.unwrap();
        assert!(
            l.length_m > 5.0 && l.length_m <= bound,
            "{name}: {l:?} (bound {bound:.0} m)"
        );
        for d in s.decks.iter().filter(|d| d.cabins > 0) {
            assert!(d.longest_route_m.is_some(), "{name}: deck {}", d.id);
        }
    }
    // With an exit on every deck nobody needs a stair, and half the accommodation
    // length between two towers is the most anyone walks along a corridor.
    let each = check::check(&builtin::get("costa-allegra").unwrap()).unwrap();
    assert_eq!(each.longest_route.as_ref().unwrap().stairs, 0);
    assert!(each.longest_route.unwrap().length_m < 45.0);
    let emb = check::check(&builtin::get("costa-allegra-embarkation").unwrap()).unwrap();
    // Deck 8 to deck 4: four flights down.
    assert_eq!(emb.longest_route.unwrap().stairs, 4);
}

#[test]
fn generated_ship_round_trips_through_json() {
    let ship = builtin::get("costa-allegra").unwrap();
    let text = serde_json::to_string(&ship).unwrap();
    let back: shipevac::ship::Ship = shipevac::files::parse_json(&text).unwrap();
    assert_eq!(back, ship);
}

/// Route building on the big ship stays interactive (measured ≈ 0.6 s in release on
/// the 2-core machine; the bound is loose for slower machines and debug builds).
#[test]
fn route_graph_of_the_big_ship_builds_quickly() {
    use shipevac::ship::routes::{GridParams, Routes};
    let ship = builtin::get("costa-allegra").unwrap();
    let t = std::time::Instant::now();
    let r = Routes::build(&ship, GridParams::default(), &[None]);
    let s = t.elapsed().as_secs_f64();
    eprintln!("Routes::build: {s:.3} s, {} nodes", r.nodes.len());
    assert!(s < 20.0, "{s} s");
}
