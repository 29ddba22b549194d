use shipevac::geometry::Vec2;
#[test]
fn dbg() {
    let (_sc, ship) =
        shipevac::files::load_scenario(std::path::Path::new("/tmp/t9b.json")).unwrap();
    let r = shipevac::ship::routes::Routes::build(&ship, Default::default(), &[None]);
    let f = r.field(&None).unwrap();
    for p in [
        Vec2::new(25.0, 10.0),
        Vec2::new(20.0, 5.0),
        Vec2::new(5.0, 5.0),
    ] {
        println!("{:?} -> {:?}", p, r.steer(f, &ship, 0, p, 0.15));
    }
}
