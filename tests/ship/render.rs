//! Deck plans are well-formed SVG with the elements an officer looks for.

use shipevac::ship::{builtin, render};

#[test]
fn plan_has_legend_walls_exits_stairs_and_routes() {
    let ship = builtin::get("costa-allegra").unwrap();
    let svg = render::render(
        &ship,
        &render::RenderOptions {
            decks: Some(vec![3]),
            routes: true,
            ..Default::default()
        },
    );
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    for needle in [
        "Deck 4",
        "EXIT",
        "▲5",
        "▼3",
        "MVZ 1",
        "20 m",
        "route graph edge",
        "atrium lounge",
    ] {
        assert!(svg.contains(needle), "{needle}");
    }
    assert_eq!(svg.matches("<g id=\"deck-").count(), 1);
    let all = render::render(&ship, &render::RenderOptions::default());
    assert_eq!(all.matches("<g id=\"deck-").count(), 8);
}
