#!/usr/bin/env python3
"""Detect on every frame of a Cornell folder and score the top grasp with the rectangle metric, with the grasp
module (docs/python.md): what `grasp detect --dataset` then `grasp eval` do, in one process.

Usage: evaluate_cornell.py [DATASET] [--model M.pt] [--split image|object]
DATASET default: $GRASP_SHARED_DATA/cornell/01. Without --split every image is scored as one set; with it, a
five-fold split is made and each test fold scored (the model is the same for every fold: this scores a model, it
is not a cross validation; grasp study trains one per fold)."""
import argparse
import os

import grasp


def main():
    shared = os.environ.get("GRASP_SHARED_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared", "data"))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dataset", nargs="?", default=os.path.join(shared, "cornell", "01"))
    ap.add_argument("--model")
    ap.add_argument("--split", choices=["image", "object"])
    a = ap.parse_args()
    ds = grasp.load_dataset(a.dataset)
    print(ds)
    detector = grasp.Detector(model=a.model)
    print(detector.description)
    images = []
    for s in ds.samples:
        bgr, depth = s.read()
        images.append(detector.detect(bgr, depth, id=s.id))
    report = grasp.evaluate(ds, grasp.Predictions(images), split=a.split or "")
    print(report.table, end="")


if __name__ == "__main__":
    main()
