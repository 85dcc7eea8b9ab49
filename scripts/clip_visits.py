#!/usr/bin/env python3
"""clip_visits.py -- which example clip a rollout's poses come from, frame by frame.

  scripts/clip_visits.py ROLLOUT.glb EXAMPLES.glb [--tools DIR]

Loads both glTF files through the independent evaluator ../shared/tools/motion_stats.py (imported
from --tools, never copied), describes every frame by its joints' positions in the root's frame
(so root travel and heading do not count), labels each rollout frame with the example clip whose
nearest frame is closest, and prints the share of frames per clip and the number of switches
between clips (a controller confined to one clip switches 0 times). EXAMPLES.glb holds the clips the
model was trained on, e.g. `anima-bake clips PACK --mirror --rate 30 -o E.anpk` then
`anima-bake export E.anpk -o E.glb`.
"""
import argparse, os, sys

ap = argparse.ArgumentParser()
ap.add_argument('rollout')
ap.add_argument('examples')
ap.add_argument('--tools', default=os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'shared', 'tools'))
a = ap.parse_args()
sys.path.insert(0, a.tools)
import motion_stats as ms  # noqa: E402

args = argparse.Namespace(fps=30.0, keep_first=True, clip=None, scale=1.0)


def features(clip):
    out = []
    for mats in clip['mats']:
        r = mats[0]
        o = (r[3], r[7], r[11])
        f = []
        for m in mats[1:]:
            d = (m[3] - o[0], m[7] - o[1], m[11] - o[2])
            f += [r[0] * d[0] + r[4] * d[1] + r[8] * d[2], r[1] * d[0] + r[5] * d[1] + r[9] * d[2],
                  r[2] * d[0] + r[6] * d[1] + r[10] * d[2]]  # R_rootᵀ d
        out.append(f)
    return out


warn = []
examples = [(c['name'], features(c)) for c in ms.load_gltf(a.examples, args, warn)]
roll = ms.load_gltf(a.rollout, args, warn)[0]
labels = []
for f in features(roll):
    best, name = float('inf'), None
    for n, frames in examples:
        for g in frames:
            d = sum((x - y) ** 2 for x, y in zip(f, g))
            if d < best:
                best, name = d, n
    labels.append(name)
switches = sum(1 for p, q in zip(labels, labels[1:]) if p != q)
print('rollout %s: %d frames, %d switches between clips' % (a.rollout, len(labels), switches))
for n, _ in examples:
    print('  %-28s %5.1f %%' % (n, 100.0 * labels.count(n) / max(1, len(labels))))
