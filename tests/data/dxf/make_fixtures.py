"""Writes the DXF fixtures of `ship import` with ezdxf (a CAD library, not this project),
and `expected.json`: each case's command-line arguments and its decks' walkable areas
worked out here analytically (not from any flattening), and the handles of the broken
drawing's bad entities.

    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install ezdxf
    /tmp/venv/bin/python tests/data/dxf/make_fixtures.py
"""

import json
import math
import os

import ezdxf

HERE = os.path.dirname(os.path.abspath(__file__))
BULGE_90 = math.tan(math.pi / 8)  # a quarter circle


def new(insunits):
    doc = ezdxf.new("R2010", setup=False)
    doc.header["$INSUNITS"] = insunits
    return doc, doc.modelspace()


def save(doc, name):
    doc.saveas(os.path.join(HERE, name))


def on(layer):
    return {"layer": layer}


def mm_deck():
    """Millimetres, a walkable outline with rounded corners (bulges), a circular hole
    (a casing), a table and a pillar (obstacles), an exit on the straight side."""
    doc, msp = new(4)
    r, w, h = 2000.0, 30000.0, 12000.0
    outline = [
        (r, 0, 0), (w - r, 0, BULGE_90), (w, r, 0), (w, h - r, BULGE_90),
        (w - r, h, 0), (r, h, BULGE_90), (0, h - r, 0), (0, r, BULGE_90),
    ]
    msp.add_lwpolyline(outline, format="xyb", close=True, dxfattribs=on("WALKABLE"))
    msp.add_circle((15000, 6000), 1500, dxfattribs=on("WALKABLE"))
    msp.add_text("Lounge", dxfattribs=on("WALKABLE")).set_placement((3000, 9000))
    msp.add_lwpolyline([(5000, 4000), (6000, 4000), (6000, 6000), (5000, 6000)],
                       close=True, dxfattribs=on("OBSTACLE"))
    msp.add_circle((24000, 6000), 300, dxfattribs=on("OBSTACLE"))
    msp.add_line((w, 5000), (w, 7000), dxfattribs=on("EXIT"))
    save(doc, "mm-deck.dxf")
    area = (w * h - (4 - math.pi) * r * r - math.pi * 1500 ** 2) / 1e6
    return {"files": ["mm-deck.dxf"], "args": [], "decks": {"mm-deck": area}}


def two_decks():
    """Metres, two drawings: deck-a (a corridor, a cabin behind a wall with a door, the
    foot of a stair), deck-b (an outline of lines and an arc, the exit)."""
    doc, msp = new(6)
    msp.add_lwpolyline([(0, 0), (20, 0), (20, 3), (0, 3)], close=True, dxfattribs=on("WALKABLE"))
    msp.add_lwpolyline([(2, 3.1), (6, 3.1), (6, 7.1), (2, 7.1)], close=True, dxfattribs=on("WALKABLE"))
    msp.add_line((3.5, 3.05), (4.5, 3.05), dxfattribs=on("DOOR"))  # 1 m door, 0.1 m wall
    msp.add_lwpolyline([(20, 0.5), (24, 0.5), (24, 2.5), (20, 2.5)], close=True, dxfattribs=on("STAIR"))
    msp.add_line((20, 0.5), (20, 2.5), dxfattribs=on("STAIR"))  # foot, on deck-a
    msp.add_line((24, 0.5), (24, 2.5), dxfattribs=on("STAIR"))  # head, on deck-b
    msp.add_text("deck-b", dxfattribs=on("STAIR_TO")).set_placement((21, 1.4))
    save(doc, "deck-a.dxf")
    doc, msp = new(6)
    msp.add_line((24, 0), (40, 0), dxfattribs=on("WALKABLE"))
    msp.add_arc((40, 1.5), 1.5, -90, 90, dxfattribs=on("WALKABLE"))
    msp.add_line((24, 3), (40, 3), dxfattribs=on("WALKABLE"))  # drawn the other way
    msp.add_line((24, 3), (24, 0), dxfattribs=on("WALKABLE"))
    msp.add_line((30, 3), (32, 3), dxfattribs=on("EXIT"))
    save(doc, "deck-b.dxf")
    return {
        "files": ["deck-a.dxf", "deck-b.dxf"],
        "args": ["--deck-z", "0", "--deck-z", "2.9"],
        "decks": {"deck-a": 20 * 3 + 4 * 4 + 1.0 * 0.1, "deck-b": 16 * 3 + math.pi * 1.5 ** 2 / 2},
        "stairs": 1,
    }


def side_by_side():
    """Unitless (millimetres by --units), two decks side by side in one model space,
    the office's own layer names (a map), a dimension layer to ignore, and an outline
    left open by 20 mm (closed, with a note)."""
    doc, msp = new(0)
    msp.add_lwpolyline([(0, 0), (20000, 0), (20000, 10000), (0, 10000)], close=True,
                       dxfattribs=on("A-FLOR"))
    msp.add_line((20000, 4000), (20000, 6000), dxfattribs=on("A-EXIT"))
    msp.add_lwpolyline([(30000, 2000), (50000, 2000), (50000, 8000), (30000, 8000), (30000, 2020)],
                       close=False, dxfattribs=on("A-FLOR"))
    msp.add_line((50000, 4000), (50000, 6000), dxfattribs=on("A-EXIT"))
    msp.add_line((0, -500), (20000, -500), dxfattribs=on("A-DIMS"))
    save(doc, "side-by-side.dxf")
    layer_map = {
        "name": "two decks on one sheet",
        "layers": {"WALKABLE": "A-FLOR", "EXIT": ["A-EXIT"]},
        "ignore": ["A-DIMS"],
        "decks": [
            {"id": "d1", "z": 0.0, "region": [[-1000, -1000], [21000, 11000]], "origin": [0, 5000]},
            {"id": "d2", "z": 3.0, "region": [[29000, -1000], [51000, 11000]], "origin": [30000, 5000]},
        ],
    }
    with open(os.path.join(HERE, "side-by-side.json"), "w") as f:
        json.dump(layer_map, f, indent=1)
    return {
        "files": ["side-by-side.dxf"],
        "args": ["--layers", "side-by-side.json", "--units", "mm"],
        "decks": {"d1": 200.0, "d2": 120.0},
    }


def blocks():
    """Metres, three decks not in the model space: deck A drawn as the block DECK_A,
    defined but never inserted (block coordinates), with a rectangular casing (a hole)
    and the foot of a stair; deck B the block DECK_B, drawn turned by -90 degrees about
    its base point (5, 5) and inserted at (100, 50) turned by +90 degrees, so it lies
    bow +x again, 100 m and 50 m off (its map origin), with a round casing (a hole), the
    stair's head and the exit, its outline on layer 0 (it takes the INSERT's layer,
    WALKABLE); deck C drawn in the paper-space layout "Deck 4" (not the active one)."""
    doc, msp = new(6)
    a = doc.blocks.new("DECK_A")
    a.add_lwpolyline([(0, 0), (20, 0), (20, 10), (0, 10)], close=True, dxfattribs=on("WALKABLE"))
    a.add_lwpolyline([(8, 4), (12, 4), (12, 6), (8, 6)], close=True, dxfattribs=on("WALKABLE"))
    a.add_lwpolyline([(20, 3), (24, 3), (24, 5), (20, 5)], close=True, dxfattribs=on("STAIR"))
    a.add_line((20, 3), (20, 5), dxfattribs=on("STAIR"))  # foot, on deck A
    a.add_line((24, 3), (24, 5), dxfattribs=on("STAIR"))  # head, on deck B
    a.add_text("B", dxfattribs=on("STAIR_TO")).set_placement((21, 3.8))

    def turned(x, y):  # deck B's own coordinates to its block's
        return (5 + y, 5 - x)

    b = doc.blocks.new("DECK_B", base_point=(5, 5))
    b.add_lwpolyline([turned(*p) for p in [(24, 0), (40, 0), (40, 8), (24, 8)]], close=True,
                     dxfattribs=on("0"))
    b.add_circle(turned(32, 4), 1.0, dxfattribs=on("WALKABLE"))
    b.add_line(turned(40, 3), turned(40, 5), dxfattribs=on("EXIT"))
    msp.add_blockref("DECK_B", (100, 50), dxfattribs={"layer": "WALKABLE", "rotation": 90})
    msp.add_text("GA plan, decks as blocks", dxfattribs=on("TITLE")).set_placement((0, -10))
    c = doc.layouts.new("Deck 4")
    c.add_lwpolyline([(0, 0), (10, 0), (10, 6), (0, 6)], close=True, dxfattribs=on("WALKABLE"))
    c.add_line((10, 2), (10, 4), dxfattribs=on("EXIT"))
    save(doc, "blocks.dxf")
    layer_map = {
        "name": "decks as blocks",
        "ignore": ["TITLE"],
        "decks": [
            {"id": "A", "z": 0.0, "block": "DECK_A"},
            {"id": "B", "z": 3.0, "block": "deck_b", "origin": [100, 50]},
            {"id": "C", "z": 6.0, "layout": "Deck 4"},
        ],
    }
    with open(os.path.join(HERE, "blocks.json"), "w") as f:
        json.dump(layer_map, f, indent=1)
    return {
        "files": ["blocks.dxf"],
        "args": ["--layers", "blocks.json"],
        "decks": {"A": 20 * 10 - 4 * 2, "B": 16 * 8 - math.pi * 1.0 ** 2, "C": 10 * 6},
        "stairs": 1,
    }


def broken():
    """Metres: an outline open by 0.5 m, a bow-tie obstacle, an exit off the walkable
    area, a layer with no role."""
    doc, msp = new(6)
    open_outline = msp.add_lwpolyline([(0, 0), (10, 0), (10, 8), (0, 8), (0, 0.5)], close=False,
                                      dxfattribs=on("WALKABLE"))
    msp.add_lwpolyline([(30, 0), (40, 0), (40, 8), (30, 8)], close=True, dxfattribs=on("WALKABLE"))
    bow_tie = msp.add_lwpolyline([(32, 2), (34, 4), (34, 2), (32, 4)], close=True,
                                 dxfattribs=on("OBSTACLE"))
    exit_off = msp.add_line((45, 3), (45, 5), dxfattribs=on("EXIT"))
    unknown = msp.add_circle((35, 6), 0.5, dxfattribs=on("FURNITURE"))
    save(doc, "broken.dxf")
    return {
        "files": ["broken.dxf"],
        "args": [],
        "handles": {
            "open outline": open_outline.dxf.handle,
            "self-intersection": bow_tie.dxf.handle,
            "exit is off the walkable boundary": exit_off.dxf.handle,
            "unknown layer": unknown.dxf.handle,
        },
    }


if __name__ == "__main__":
    cases = {"mm-deck": mm_deck(), "two-decks": two_decks(), "side-by-side": side_by_side(),
             "blocks": blocks(), "broken": broken()}
    cases["ezdxf"] = ezdxf.__version__
    with open(os.path.join(HERE, "expected.json"), "w") as f:
        json.dump(cases, f, indent=1)
        f.write("\n")
