#!/usr/bin/env python3
"""`grasp detect --camera` and `grasp bench real` run one chain with one set of defaults (pipeline/detect_frame.h):
this runs both on every masked frame of a folder and checks that the top-1 each gives is the same rectangle, so that
the bench's counts (top-1 on a masked object, spanning it) are what a user of detect gets. Prints the bench's counts.

Usage: detect_matches_bench.py GRASP FOLDER GRIPPER.json WORK_DIR [--model M]
Frames are found the way `grasp bench real` finds them; the colour beside `depth_N.*` is `color_N.png` (the
gqcnn_primesense layout). Exits 1 when a frame's top-1 differs or a command fails."""
import json, pathlib, subprocess, sys

grasp, folder, gripper, work = sys.argv[1:5]
extra = sys.argv[5:]
folder, work = pathlib.Path(folder), pathlib.Path(work)
work.mkdir(parents=True, exist_ok=True)
bench_out = work / "bench.json"
subprocess.run([grasp, "bench", "real", "--dataset", str(folder), "--gripper", gripper, "--trials", "0",
                "--top-k", "1", "--out", str(bench_out)] + extra, check=True, stdout=subprocess.DEVNULL,
               stderr=subprocess.DEVNULL)
bench = json.loads(bench_out.read_text())
camera = folder / "intrinsics.json"
checked = differ = 0
for f in bench["frames"]:
    if f.get("top1_on_object") is None:  # no mask: not one of the frames the counts are over
        continue
    depth = next((p for p in sorted((folder / f["id"]).parent.glob(pathlib.Path(f["id"]).name + ".*"))), None)
    rgb = depth.parent / (depth.stem.replace("depth", "color") + ".png")
    out = work / (f["id"].replace("/", "_") + ".json")
    subprocess.run([grasp, "detect", "--rgb", str(rgb), "--depth", str(depth), "--camera", str(camera), "--gripper",
                    gripper, "--out", str(out)] + extra, check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    top = json.loads(out.read_text())["images"][0]["grasps"][0]
    ref = f["grasps"][0]["detected"]
    same = all(abs(top[k] - ref[k]) <= 1e-6 for k in ("x", "y", "theta", "w", "h"))
    checked += 1
    differ += not same
    print(f"{f['id']:28s} {'same' if same else 'DIFFERENT'} top-1 (x {top['x']:.1f}, y {top['y']:.1f}, w {top['w']:.1f})"
          f"  on a masked object: {f['top1_on_object']}, spanning it: {f['top1_line_leaves_object']}")
t = bench["total"]
print(f"{checked} masked frames, {differ} with another top-1; bench real: top-1 on a masked object in "
      f"{t['top1_on_object']}, spanning it in {t['top1_on_object_line_leaves_both_sides']}")
sys.exit(1 if differ or checked == 0 else 0)
