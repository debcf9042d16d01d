#!/usr/bin/env python3
"""Per-fold paired differences of two studies on the same split (top-1 at IoU 0.25): A - B per fold, their mean,
and the spread (sample std) of each study's folds. Usage: scripts/paired_folds.py STUDY_A STUDY_B"""
import json, statistics, sys

a, b = (json.load(open(f"{d}/report.json")) for d in sys.argv[1:3])
sa, sb = (json.load(open(f"{d}/split.json")) for d in sys.argv[1:3])
if [f["test"] for f in sa["folds"]] != [f["test"] for f in sb["folds"]]:
    sys.exit("the two studies do not share their test folds")
fa = [f["accuracy"]["0.25"] * 100 for f in a["folds"]]
fb = [f["accuracy"]["0.25"] * 100 for f in b["folds"]]
d = [x - y for x, y in zip(fa, fb)]
print(f"A: {a.get('title', sys.argv[1])}: " + ", ".join(f"{x:.1f}" for x in fa) + f"  (mean {statistics.mean(fa):.1f}, std {statistics.stdev(fa):.1f})")
print(f"B: {b.get('title', sys.argv[2])}: " + ", ".join(f"{x:.1f}" for x in fb) + f"  (mean {statistics.mean(fb):.1f}, std {statistics.stdev(fb):.1f})")
print("A - B per fold: " + ", ".join(f"{x:+.1f}" for x in d) + f"; mean {statistics.mean(d):+.1f}, std of the differences {statistics.stdev(d):.1f}")
