#!/usr/bin/env python3
"""The bottleneck experiment of issue 35 (item 4), measured with PedPy: flow through a
2 m long bottleneck between two rooms by its width, for the calibration against
Seyfried et al. 2009 (specific flow 1.61 / 1.86 / 1.90 / 1.93 / 1.97 p/(m·s) at 0.8–1.2 m),
Kretz et al. 2006 and Liddle et al. 2011 (≈ 1.9–2.2 p/(m·s) up to 2.5 m).

    cargo build --release && bash tests/tools/run.sh   # once: the pinned PedPy venv
    target/python-tools/bin/python tools/bottleneck_table.py [--seeds 3] [--door]
        [--figure docs/bottleneck-flow.svg] [--params '{"behind_weight": 0.5}']

Geometry (as JuPedSim's replica of Seyfried's set-up): a waiting room 8 m × 8 m, the
bottleneck 2 m long and b wide centred on it, a room 4 m deep behind with its whole far
wall an exit. 150 people of free speed 1.2–1.46 m/s (young walkers; no IMO door cap)
start in the waiting room's first 6 m. Flow: PedPy's N-t across the bottleneck's middle,
the steady part between the 15th and the 135th crossing. A measurement, not a test:
it prints the table.
"""
import argparse
import json
import pathlib
import subprocess
import sys
import tempfile

import pedpy

ROOT = pathlib.Path(__file__).resolve().parent.parent
BIN = ROOT / "target" / "release" / "shipevac"
WIDTHS = [0.8, 1.0, 1.2, 1.6, 2.0, 2.4]
N = 150


PARAMS = {}


def scenario(b, seed):
    lo, hi = 4.0 - b / 2, 4.0 + b / 2
    outer = [[0, 0], [8, 0], [8, lo], [10, lo], [10, 0], [14, 0], [14, 8], [10, 8], [10, hi],
             [8, hi], [8, 8], [0, 8]]
    return {
        "name": f"bottleneck {b} m",
        "ship": {"name": "bottleneck", "decks": [{"id": "d0", "name": "d0", "z": 0,
                 "walkable": [{"outer": outer}],
                 "exits": [{"id": "out", "segment": [[14, 0], [14, 8]]}]}]},
        "population": {"groups": [{"count": N, "demographic": {"custom": {
            "flat": [1.2, 1.46], "stairs_down": [0.8, 1.0], "stairs_up": [0.6, 0.8]}},
            "placement": {"region": {"deck": "d0", "polygon": [[0, 0], [6, 0], [6, 8], [0, 8]]}}}]},
        "params": {"door_specific_flow": None, **PARAMS},
        "time_limit_s": 400,
        "seed": seed,
    }


def flow(b, seed, tmp):
    sc = tmp / f"b{b}-{seed}.json"
    sc.write_text(json.dumps(scenario(b, seed)))
    traj = tmp / f"b{b}-{seed}.txt"
    subprocess.run([str(BIN), "run", str(sc), "--trajectories", str(traj), "--frame-dt", "0.1"],
                   check=True, stdout=subprocess.DEVNULL)
    t = pedpy.load_trajectory_from_txt(trajectory_file=traj)
    line = pedpy.MeasurementLine([(9.0, 4.0 - b / 2), (9.0, 4.0 + b / 2)])
    nt, crossing = pedpy.compute_n_t(traj_data=t, measurement_line=line)
    times = sorted(crossing["frame"] / t.frame_rate)
    k1, k2 = 15, min(135, len(times) - 1)
    return (k2 - k1) / (times[k2] - times[k1]), len(times)


def door_flow(seed, tmp):
    """The exit door of tests/physics/door_queue.rs: 200 men under 30 (IMO's 1.11–1.85 m/s)
    in a 10 m × 8 m room leave by a 1 m exit in its east wall, no cap; (n − 1) / (last −
    first crossing), as that test (Kretz et al. 2006: 1.71–2.02 p/s; Seyfried 2009: 1.90)."""
    sc = {"name": "1 m exit door", "ship": {"name": "room", "decks": [{
        "id": "d0", "name": "d0", "z": 0, "walkable": [{"outer": [[0, 0], [10, 0], [10, 8], [0, 8]]}],
        "exits": [{"id": "door", "segment": [[10, 3.5], [10, 4.5]]}]}]},
        "population": {"groups": [{"count": 200, "demographic": {"group": "male_under_30"},
            "placement": {"region": {"deck": "d0", "polygon": [[0, 0], [8, 0], [8, 8], [0, 8]]}}}]},
        "params": {"door_specific_flow": None, **PARAMS}, "time_limit_s": 600, "seed": seed}
    path, out = tmp / f"door-{seed}.json", tmp / f"door-{seed}-out.json"
    path.write_text(json.dumps(sc))
    subprocess.run([str(BIN), "run", str(path), "--outcomes", str(out)], check=True,
                   stdout=subprocess.DEVNULL)
    e = json.loads(out.read_text())[0]["exits"][0]
    return (e["count"] - 1) / (e["last_s"] - e["first_s"])


# Seyfried et al. 2009 (2 m long bottleneck) and Liddle et al. 2011: (width, specific flow).
SEYFRIED = [(0.8, 1.61), (0.9, 1.86), (1.0, 1.90), (1.1, 1.93), (1.2, 1.97)]
LIDDLE = [(1.0, 2.02), (1.2, 2.11), (1.6, 2.1), (2.0, 2.2), (2.5, 2.22)]


def figure(path, series):
    """Specific flow by width, the model (one series per parameter set, as (label, rows))
    against the experiments and the issue's band."""
    import matplotlib
    matplotlib.use("svg")
    import matplotlib.pyplot as plt
    matplotlib.rcParams["svg.hashsalt"] = "shipevac"  # the same figure, the same bytes
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.axhspan(0.85 * 1.9, 1.15 * 1.9, color="0.9", label="1.9 ± 15 % (issue 35)")
    ax.plot(*zip(*SEYFRIED), "s", color="tab:blue", label="Seyfried et al. 2009")
    ax.plot(*zip(*LIDDLE), "^", color="tab:green", label="Liddle et al. 2011")
    for (label, rows), colour in zip(series, ["tab:red", "tab:orange"]):
        ax.plot([b for b, _ in rows], [j for _, j in rows], "o-", color=colour, label=label)
    ax.set_xlabel("bottleneck width b [m]")
    ax.set_ylabel("specific flow J / b [p/(m·s)]")
    ax.set_ylim(0, 2.6)
    ax.set_title("Flow through a 2 m long bottleneck")
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(path, metadata={"Date": None})


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--params", default="{}", help="social-force overrides, JSON (exploring)")
    ap.add_argument("--widths", default=",".join(map(str, WIDTHS)))
    ap.add_argument("--figure", help="write the specific flow by width as an SVG here")
    ap.add_argument("--door", action="store_true",
                    help="also the 1 m exit door of tests/physics/door_queue.rs")
    a = ap.parse_args()
    PARAMS.update(json.loads(a.params))
    widths = [float(w) for w in a.widths.split(",")]
    print("| width [m] | flow [p/s] | specific flow [p/(m·s)] | crossed |")
    print("|---|---|---|---|")
    rows = []
    with tempfile.TemporaryDirectory() as d:
        if a.figure and PARAMS:
            # the figure sets the candidate beside the defaults
            candidate = dict(PARAMS)
            PARAMS.clear()
            base = [(b, flow(b, s + 1, pathlib.Path(d))[0] / b)
                    for b in widths for s in range(a.seeds)]
            PARAMS.update(candidate)
            defaults = [(b, sum(j for w, j in base if w == b) / a.seeds) for b in widths]
        for b in widths:
            fs, ns = zip(*(flow(b, s + 1, pathlib.Path(d)) for s in range(a.seeds)))
            j = sum(fs) / len(fs)
            rows.append((b, j / b))
            print(f"| {b} | {j:.2f} | {j / b:.2f} | {min(ns)}–{max(ns)} of {N} |")
            sys.stdout.flush()
        if a.door:
            fs = [door_flow(s + 1, pathlib.Path(d)) for s in range(a.seeds)]
            print(f"| 1 m exit door, men under 30 | {sum(fs) / len(fs):.2f} | "
                  f"{sum(fs) / len(fs):.2f} | {min(fs):.2f}–{max(fs):.2f} over the seeds |")
    if a.figure:
        if PARAMS:
            series = [("shipevac, defaults", defaults),
                      ("shipevac, " + ", ".join(f"{k} {v}" for k, v in PARAMS.items()), rows)]
        else:
            series = [("shipevac, defaults", rows)]
        figure(a.figure, series)


if __name__ == "__main__":
    main()
