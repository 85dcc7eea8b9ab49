#!/usr/bin/env python3
"""knee_jerk.py -- peak third difference of the knees' world positions (m/s^3) at 30 Hz.

  scripts/knee_jerk.py FILE... [--scale S] [--clip NAME] [--tools DIR]

Loads BVH or glTF through the independent evaluator ../shared/tools/motion_stats.py (imported from
--tools, default ../shared/tools next to the repository; never copied), resampled to 30 Hz, a
converter's T-pose frame 0 dropped as motion_stats drops it, and prints per clip the largest
|p[f+3] - 3 p[f+2] + 3 p[f+1] - p[f]| * 30^3 of each knee joint (names ending in LowerLeg, or
CMU's LeftLeg / RightLeg). tests/content/humanoid/locomotion_test.cpp computes the same number on
the authored clips.
"""
import argparse, math, os, sys

ap = argparse.ArgumentParser()
ap.add_argument('files', nargs='+')
ap.add_argument('--scale', type=float, default=1.0)
ap.add_argument('--clip')
ap.add_argument('--tools', default=os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'shared', 'tools'))
a = ap.parse_args()
sys.path.insert(0, a.tools)
import motion_stats as ms  # noqa: E402

KNEES = ('leftlowerleg', 'rightlowerleg', 'leftleg', 'rightleg')
args = argparse.Namespace(fps=30.0, keep_first=False, clip=a.clip, scale=a.scale)
for path in a.files:
    warn = []
    clips = ms.load_bvh(path, args, warn) if path.lower().endswith('.bvh') else ms.load_gltf(path, args, warn)
    for c in clips:
        if a.clip and c['name'] != a.clip:
            continue
        P = [[(m[3] * a.scale, m[7] * a.scale, m[11] * a.scale) for m in fr] for fr in c['mats']]
        peaks = []
        for i, name in enumerate(c['names']):
            if name.lower() not in KNEES:
                continue
            jerk = [math.sqrt(sum((P[f + 3][i][k] - 3 * P[f + 2][i][k] + 3 * P[f + 1][i][k] - P[f][i][k]) ** 2
                                  for k in range(3))) * 30.0 ** 3 for f in range(len(P) - 3)]
            peaks.append('%s %.0f' % (name, max(jerk)))
        print('%s %s: %d frames; %s' % (os.path.basename(path), c['name'], len(P), ', '.join(peaks)))
