#!/usr/bin/env python3
"""Held-out planner scenarios: the five demonstrations with other heights, gaps and spacings,
written once (python3 generate.py) and never tuned on (docs/planner.md, "Held-out scenarios")."""
import json, random

rng = random.Random(20261217)

def floor(x0, x1, y=0.0, dx=0.25, t="load"):
    out, x = [], x0
    while x <= x1 + 1e-6:
        out.append({"at": [round(x, 3), round(y, 3)], "type": t})
        x += dx
    return out

def box(x0, y0, x1, y1):
    return [[round(x0, 3), round(y0, 3)], [round(x1, 3), round(y0, 3)], [round(x1, 3), round(y1, 3)], [round(x0, 3), round(y1, 3)]]

def write(name, sc):
    sc = {"anima_planner_scenario": 1, "name": name, **sc}
    json.dump(sc, open(name + ".json", "w"), indent=1)

for i in range(4):
    # Walking: another length, another spacing, a low step or two on the way.
    L = rng.uniform(4.0, 9.0); dx = rng.uniform(0.18, 0.35)
    obs = [box(-0.5, -0.3, L + 0.5, 0.0)]
    g = floor(0.0, L, 0.0, dx)
    if i % 2:
        x0 = rng.uniform(1.5, L - 2.0); h = rng.uniform(0.08, 0.18)
        obs.append(box(x0, 0.0, x0 + 0.9, h))
        g = [p for p in g if not (x0 - 0.05 <= p["at"][0] <= x0 + 0.95)] + floor(x0 + 0.1, x0 + 0.8, h, dx)
    write(f"walking_{i}", {"bounds": [-0.5, -0.3, L + 0.5, 3.0], "obstacles": obs, "grasps": g,
                            "start": {"position": [0.0, 0.0], "facing": "right", "mode": "walking"},
                            "goal": {"position": [round(L - 0.5, 3), 0.95], "radius": 0.2}})
    # Monkey bars: another height, spacing and count.
    H = rng.uniform(2.45, 2.75); sp = rng.uniform(0.3, 0.5); n = rng.randint(7, 14)
    obs = [box(-1.0, -0.3, n * sp + 1.0, 0.0)]; g = []
    for k in range(n):
        x = k * sp
        obs.append(box(x - 0.03, H, x + 0.03, H + 0.06)); g.append({"at": [round(x, 3), round(H, 3)], "type": "pendent"})
    write(f"monkey_bars_{i}", {"bounds": [-1.0, -0.3, n * sp + 1.0, H + 0.6], "obstacles": obs, "grasps": g,
                                "start": {"position": [0.0, round(H, 3)], "facing": "right", "mode": "swinging"},
                                "goal": {"position": [round((n - 2) * sp, 3), round(H - 1.07, 3)], "radius": 0.2}})
    # Climbing: another wall height and hold spacing, the wall further or nearer.
    W = rng.uniform(1.5, 3.5); T = rng.uniform(1.8, 2.3); hs = rng.uniform(0.3, 0.42)
    holds, y = [], 0.35
    while y < T - 0.1:
        holds.append({"at": [round(W, 3), round(y, 3)], "type": "hybrid"}); y += hs
    g = floor(0.0, W - 0.25) + holds + floor(W + 0.1, W + 3.0, T)
    write(f"climbing_{i}", {"bounds": [-0.5, -0.3, W + 3.5, T + 2.5],
                             "obstacles": [box(-0.5, -0.3, W + 3.5, 0.0), box(W, 0.0, W + 3.5, T)], "grasps": g,
                             "start": {"position": [0.0, 0.0], "facing": "right", "mode": "walking"},
                             "goal": {"position": [round(W + 2.0, 3), round(T + 0.95, 3)], "radius": 0.2}})
    # Crawling: another overhang height and length.
    C = rng.uniform(1.0, 1.2); x0 = rng.uniform(1.5, 2.5); l = rng.uniform(1.5, 3.5)
    write(f"crawling_{i}", {"bounds": [-0.5, -0.3, x0 + l + 3.0, 3.0],
                             "obstacles": [box(-0.5, -0.3, x0 + l + 3.0, 0.0), box(x0, C, x0 + l, 3.0)],
                             "grasps": floor(0.0, x0 + l + 2.6, 0.0, rng.uniform(0.18, 0.25)),
                             "start": {"position": [0.0, 0.0], "facing": "right", "mode": "walking"},
                             "goal": {"position": [round(x0 + l + 1.6, 3), 0.95], "radius": 0.2}})
    # Complex: wall, bars over a pit, platform with an overhang, each with other sizes; grasps
    # generated along the surfaces (no hand-placed points) in half of them.
    T = rng.uniform(1.8, 2.2); w0 = rng.uniform(2.5, 3.5); wl = rng.uniform(2.0, 3.5); pit = rng.uniform(1.8, 2.6)
    by = T + rng.uniform(2.05, 2.2); bs = rng.uniform(0.35, 0.45)
    p0 = w0 + wl; p1 = p0 + pit; oh0 = p1 + rng.uniform(1.0, 2.0); ol = rng.uniform(1.5, 2.5); end = oh0 + ol + 2.5
    obs = [box(-0.5, -0.3, end, 0.0), box(w0, 0.0, p0, T), box(p1, 0.0, end, T), box(oh0, T + 1.1, oh0 + ol, T + 2.8)]
    g = floor(0.0, w0 - 0.25)
    y = 0.35
    while y < T - 0.1:
        g.append({"at": [round(w0, 3), round(y, 3)], "type": "hybrid"}); y += 0.35
    g += floor(w0 + 0.1, p0 - 0.15, T)
    x = p0 + 0.25
    while x < p1 - 0.1:
        obs.append(box(x - 0.03, by, x + 0.03, by + 0.06)); g.append({"at": [round(x, 3), round(by, 3)], "type": "pendent"}); x += bs
    g += floor(p1 + 0.1, end - 0.3, T, 0.2)
    write(f"complex_{i}", {"bounds": [-0.5, -0.3, end, T + 2.8], "obstacles": obs, "grasps": g,
                            "start": {"position": [0.0, 0.0], "facing": "right", "mode": "walking"},
                            "goal": {"position": [round(end - 1.3, 3), round(T + 0.95, 3)], "radius": 0.2}})
