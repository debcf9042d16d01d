#!/usr/bin/env python3
"""Detect, refine and plan grasps on one real RGB-D frame with the grasp module (docs/python.md).

Usage: detect_refine_plan.py [FOLDER] [--calibration CAL.json]
FOLDER holds color_0.png, depth_0.npy (or .png) and intrinsics.json (a camera file); default: the G-Q-CNN
PrimeSense clutter frame of the recorded data ($GRASP_SHARED_DATA/rgbd_real/gqcnn_primesense). The plan maps the
refined grasps through an eye-to-hand calibration into the Dobot Magician's joints: give your camera's (default:
the shipped example calibration, which is another camera's, so expect most grasps to be out of reach)."""
import argparse
import os
import sys

import grasp


def find(folder, *names):
    for n in names:
        for root, _, files in os.walk(folder):
            if n in files:
                return os.path.join(root, n)
    sys.exit(f"{folder}: no {' or '.join(names)}")


def main():
    shared = os.environ.get("GRASP_SHARED_DATA", os.path.join(os.path.dirname(__file__), "..", "..", "..", "shared", "data"))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("folder", nargs="?", default=os.path.join(shared, "rgbd_real", "gqcnn_primesense"))
    ap.add_argument("--calibration", default=grasp.shipped_calibration())
    a = ap.parse_args()
    rgb = find(a.folder, "color_0.png")
    depth = find(a.folder, "depth_0.npy", "depth_0.png")
    camera = find(a.folder, "intrinsics.json")

    frame = grasp.load_frame(rgb, depth, camera)  # the depth in metres through the camera file, undistorted
    print(f"{rgb}: {frame}; {frame.depth_note}")
    detector = grasp.Detector()  # the shipped REM model (or the depth-blob baseline without the network)
    print(detector.description)
    detections = detector.detect_frame(frame, id="color_0")
    print(f"{len(detections)} grasps, best: {detections[0]}")

    refined = grasp.Refiner().refine(frame.depth, frame.camera, detections)
    fc = [g for g in refined.images[0].grasps if g.grasp3d.force_closure]
    print(f"refined: {len(fc)} of {len(refined.images[0].grasps)} in force closure")
    if fc:
        g = fc[0].grasp3d
        print(f"first in force closure: centre {g.center_m.round(4)} m, opening {g.opening_mm:.1f} mm")

    targets = grasp.plan(refined, grasp.load_calibration(a.calibration))
    print(targets.summary.strip())


if __name__ == "__main__":
    main()
