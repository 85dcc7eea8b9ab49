#!/usr/bin/env python3
"""Grasp-surface variants of the planner scenarios (docs/planner.md, "Grasp surfaces"), written once
(python3 surfaces.py in content/planner). Each hand-placed grasp point is moved onto the obstacle
edge it lies on; the points of one type on one edge become surfaces spanning them (split where a gap exceeds 1.5
spacings), extended by half the spacing at each end (clipped to the edge). Points on no edge stay points. Surfaces run
with their free side on the left of from -> to (the outward normal of the obstacle)."""
import json, math, statistics

def area2(poly):
    return sum(a[0] * b[1] - b[0] * a[1] for a, b in zip(poly, poly[1:] + poly[:1]))

def edges(obstacles):
    for i, poly in enumerate(obstacles):
        ccw = area2(poly) >= 0
        for e in range(len(poly)):
            a, b = poly[e], poly[(e + 1) % len(poly)]
            if ccw: a, b = b, a  # outward normal to the left of a -> b
            yield (i, e), a, b

def param(a, b, p):
    d = (b[0] - a[0], b[1] - a[1]); l2 = d[0] ** 2 + d[1] ** 2
    t = max(0.0, min(1.0, ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2))
    q = (a[0] + t * d[0], a[1] + t * d[1])
    return t, math.hypot(q[0] - p[0], q[1] - p[1]), math.sqrt(l2)

def type_of(a, b):
    d = (b[0] - a[0], b[1] - a[1]); l = math.hypot(*d); ny = d[0] / l
    return "load" if ny > 1 / math.sqrt(2) else ("pendent" if ny < -1 / math.sqrt(2) else "hybrid")

def convert(sc, name, comment):
    groups, points = {}, []
    for g in sc["grasps"]:
        best = None
        for key, a, b in edges(sc["obstacles"]):
            t, dist, l = param(a, b, g["at"])
            if dist < 0.02:
                rank = (type_of(a, b) != g["type"], dist)
                if best is None or rank < best[0]: best = (rank, key, a, b, t, l)
        if best is None: points.append(g); continue
        _, key, a, b, t, l = best
        groups.setdefault((key, g["type"]), (a, b, l, []))[3].append(t * l)
    surfaces = []
    for (key, typ), (a, b, l, s) in sorted(groups.items()):
        s.sort()
        gap = statistics.median([y - x for x, y in zip(s, s[1:])]) if len(s) > 1 else 0.2
        runs = [[s[0]]]  # a gap over 1.5 spacings (an obstacle on the edge) splits the surface
        for x, y in zip(s, s[1:]):
            if y - x > 1.5 * gap: runs.append([])
            runs[-1].append(y)
        at = lambda v: [round(a[0] + (b[0] - a[0]) * v / l, 4), round(a[1] + (b[1] - a[1]) * v / l, 4)]
        for r in runs:
            s0, s1 = max(0.0, r[0] - 0.5 * gap), min(l, r[-1] + 0.5 * gap)
            surfaces.append({"from": at(s0), "to": at(s1), "type": typ})
    out = {k: v for k, v in sc.items() if k != "grasps"}
    out["name"], out["comment"] = name, comment
    if points: out["grasps"] = points
    out["grasp_surfaces"] = surfaces
    return out

def write(path, sc):
    json.dump(sc, open(path, "w"), indent=1)

for n in ["walking", "climbing", "crawling", "complex"]:
    sc = json.load(open(n + ".json"))
    write(n + "_surfaces.json", convert(sc, n + "_surfaces", f"{n}.json with its grasp points made grasp surfaces (surfaces.py)."))
# The monkey bars as one continuous bar with a pendent underside.
mb = json.load(open("monkey_bars.json"))
x0, x1 = mb["obstacles"][1][0][0], mb["obstacles"][-1][1][0]
mb["obstacles"] = [mb["obstacles"][0], [[x0, 2.57], [x1, 2.57], [x1, 2.63], [x0, 2.63]]]
mb.pop("grasps")
mb["name"], mb["comment"] = "monkey_bars_surfaces", "monkey_bars.json with one continuous bar, its underside a pendent surface (surfaces.py)."
mb["grasp_surfaces"] = [{"from": [x1, 2.57], "to": [x0, 2.57], "type": "pendent"}]
write("monkey_bars_surfaces.json", mb)
# Every obstacle edge a surface typed by its normal: the continuous counterpart of generated grasps.
cl = json.load(open("climbing.json"))
cl["grasps"] = "surfaces"
cl["name"], cl["comment"] = "climbing_edge_surfaces", "climbing.json with every obstacle edge a grasp surface (\"grasps\": \"surfaces\")."
write("climbing_edge_surfaces.json", cl)
# Held out: the first two of each kind, converted the same way (the bars stay separate).
for n in ["walking", "monkey_bars", "climbing", "crawling", "complex"]:
    for i in range(2):
        sc = json.load(open(f"heldout/{n}_{i}.json"))
        write(f"heldout/{n}_{i}_surfaces.json", convert(sc, f"{n}_{i}_surfaces", f"heldout/{n}_{i}.json with its grasp points made grasp surfaces (surfaces.py)."))
