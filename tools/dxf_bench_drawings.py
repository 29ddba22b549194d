"""A 10-deck general arrangement in millimetres, ~5,000 entities (a corridor, a stair
landing, 100 cabins with door lines, a bed and two tables each, two exits and a stair to
the next deck per drawing), for timing `shipevac ship import` (docs/performance.md).

    /path/to/venv/bin/python tools/dxf_bench_drawings.py OUT_DIR
    shipevac ship import OUT_DIR/deck{0..9}.dxf $(for k in $(seq 0 9); do echo --deck-z $((k*3)); done) --out ship.json
"""
import ezdxf, json, os, sys
out = sys.argv[1]
n_decks = 10
total = 0
for k in range(n_decks):
    doc = ezdxf.new("R2010", setup=False); doc.header["$INSUNITS"] = 4
    m = doc.modelspace(); W = lambda l: {"layer": l}
    m.add_lwpolyline([(0, -1000), (150000, -1000), (150000, 1000), (0, 1000)], close=True, dxfattribs=W("WALKABLE"))
    m.add_lwpolyline([(-8000, -1000), (-4000, -1000), (-4000, 1000), (-8000, 1000)], close=True, dxfattribs=W("WALKABLE"))
    m.add_line((150000, -800), (150000, 800), dxfattribs=W("EXIT"))
    m.add_line((-8000, -800), (-8000, 800), dxfattribs=W("EXIT"))
    for i in range(50):
        x0 = 1000 + i * 2900
        for side in (-1, 1):
            y0, y1 = side * 1100, side * 5100
            m.add_lwpolyline([(x0, y0), (x0 + 2800, y0), (x0 + 2800, y1), (x0, y1)], close=True, dxfattribs=W("WALKABLE"))
            m.add_line((x0 + 950, side * 1050), (x0 + 1850, side * 1050), dxfattribs=W("DOOR"))
            yb = side * 3000
            m.add_lwpolyline([(x0 + 100, yb), (x0 + 1000, yb), (x0 + 1000, yb + side * 2000), (x0 + 100, yb + side * 2000)], close=True, dxfattribs=W("OBSTACLE"))
            m.add_circle((x0 + 2200, side * 4200), 300, dxfattribs=W("OBSTACLE"))
            m.add_circle((x0 + 2200, side * 2600), 200, dxfattribs=W("OBSTACLE"))
    if k < n_decks - 1:
        m.add_lwpolyline([(-4000, -900), (0, -900), (0, 900), (-4000, 900)], close=True, dxfattribs=W("STAIR"))
        m.add_line((0, -900), (0, 900), dxfattribs=W("STAIR"))
        m.add_line((-4000, -900), (-4000, 900), dxfattribs=W("STAIR"))
        m.add_text(f"deck{k+1}", dxfattribs=W("STAIR_TO")).set_placement((-3500, 0))
    total += len(m)
    doc.saveas(os.path.join(out, f"deck{k}.dxf"))
print("entities", total)
