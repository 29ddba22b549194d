//! Guarantee: no centre ever ends a step outside the walkable area or inside an obstacle,
//! in dense crowds too (IMO test 6 checks the sparse case).

use shipevac::geometry::Vec2;
use shipevac::scenario::run_replications;
use shipevac::ship::validate::is_free;

#[test]
fn three_hundred_people_crushed_into_a_room_with_a_pillar_stay_in_free_space() {
    let (mut sc, mut ship) = shipevac::verification::scenario(4);
    // 300 people in 40 m² (7.5 p/m², bodies overlapping from the start), a pillar in the
    // way of the door, every step recorded.
    ship.decks[0].obstacles.push(vec![
        Vec2::new(6.0, 2.2),
        Vec2::new(6.6, 2.2),
        Vec2::new(6.6, 2.8),
        Vec2::new(6.0, 2.8),
    ]);
    sc.population.groups[0].count = 300;
    sc.sim.trajectory_dt = Some(sc.sim.dt);
    sc.time_limit_s = Some(30.0);
    // Denser than the service's start-density budget (4 p/m²) on purpose.
    let budgets = shipevac::scenario::budget::Budgets {
        start_density: 10.0,
        ..Default::default()
    };
    let world = sc
        .parse_within(ship.clone(), &budgets)
        .expect("valid")
        .world()
        .clone();
    let o = &run_replications(&world, 5, 1)[0];
    let deck = &ship.decks[0];
    let mut checked = 0usize;
    for f in &o.frames[1..] {
        for a in &f.agents {
            let p = Vec2::new(f64::from(a.2), f64::from(a.3));
            assert!(
                is_free(deck, p),
                "agent {} at t = {} is at {:?}, not in free space",
                a.0,
                f.t,
                p
            );
            checked += 1;
        }
    }
    assert!(checked > 300 * 1000, "{checked} positions checked");
    assert!(o.evacuated > 0);
}
