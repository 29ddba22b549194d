//! IMO MSC.1/Circ.1533 verification tests 1–11, each on its scenario file in
//! `examples/verification/`. The expectations live in `shipevac::verification`, shared
//! with `shipevac verify`, so the table a user certifies with is the one tested here.

use shipevac::verification::run_test;

fn assert_passes(n: u32) {
    let c = run_test(n);
    assert!(
        c.pass,
        "IMO test {n} ({}): expected {}, measured {}",
        c.name, c.expectation, c.result
    );
}

#[test]
fn imo_01_corridor_speed_takes_40_s() {
    assert_passes(1);
}
#[test]
fn imo_02_stair_up_takes_10_s() {
    assert_passes(2);
}
#[test]
fn imo_03_stair_down_takes_10_s() {
    assert_passes(3);
}
#[test]
fn imo_04_exit_flow_at_most_1_33_per_s() {
    assert_passes(4);
}
#[test]
fn imo_05_each_starts_at_its_response_time() {
    assert_passes(5);
}
#[test]
fn imo_06_nobody_inside_a_wall_round_a_corner() {
    assert_passes(6);
}
#[test]
fn imo_07_speeds_and_shares_of_the_population() {
    assert_passes(7);
}
#[test]
fn imo_08_counter_flow_slows_the_main_group() {
    assert_passes(8);
}
#[test]
fn imo_09_closing_half_the_exits_doubles_the_time() {
    assert_passes(9);
}
#[test]
fn imo_10_everyone_uses_the_assigned_exit() {
    assert_passes(10);
}
#[test]
fn imo_11_queue_at_the_stair_base() {
    assert_passes(11);
}
