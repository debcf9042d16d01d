#!/usr/bin/env python3
"""The Python module's speed against the same work in C++, side by side in one run (docs/python.md, "Speed").
Prints one JSON object (format grasp-bench-python/1):
  detect_refine   one frame's detect + refine through Python (grasp.Detector.detect, grasp.Refiner.refine) and
                  the same library calls in a C++ loop (grasp._bench_detect_refine), the model loaded once;
                  medians of --runs interleaved runs and their ratio (bar: within 10 %);
  dataset_loop    the Cornell frames detected in one Python process (the dataset read, the model loaded, each
                  sample read and detected) against one `grasp detect --dataset` call (a process), --loops
                  interleaved repetitions, medians and ratio (bar: 1.1);
  threads         two frames' detect + refine in two Python threads against one after the other, OpenMP threads 1,
                  medians of --runs and ratio (bar: 0.7), each frame's own median and the ratio perfect scaling
                  would give (the longer frame over both).
Usage: bench_python.py GRASP_EXE [--shared DIR] [--runs 20] [--loops 2] [--out FILE]
Run it with the build tree's package on the path: PYTHONPATH=build/python /usr/bin/python3 scripts/bench_python.py
build/apps/grasp."""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import threading
import time

# One OpenMP thread per detection (the threads part's condition; the other parts compare like with like).
os.environ.setdefault("OMP_NUM_THREADS", "1")
import grasp  # noqa: E402


def median(xs):
    return statistics.median(xs)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("grasp_exe")
    ap.add_argument("--shared", default=os.environ.get("GRASP_SHARED_DATA", "../shared/data"))
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--loops", type=int, default=2)
    ap.add_argument("--out")
    a = ap.parse_args()
    real = os.path.join(a.shared, "rgbd_real", "gqcnn_primesense")
    camera = os.path.join(real, "intrinsics.json")
    frames = [grasp.load_frame(os.path.join(real, "clutter", f"color_{i}.png"),
                               os.path.join(real, "clutter", f"depth_{i}.npy"), camera) for i in (0, 1)]
    det, ref = grasp.Detector(), grasp.Refiner()
    f0 = frames[0]

    def py_once(f):
        t = time.perf_counter()
        ref.refine(f.depth, f.camera, det.detect(f.bgr, f.depth, f.camera))
        return time.perf_counter() - t

    py_once(f0)  # warm-up of both (first-call allocations)
    grasp._bench_detect_refine(det, ref, f0.bgr, f0.depth, f0.camera, 1)
    py, cpp = [], []
    for _ in range(a.runs):
        py.append(py_once(f0))
        cpp.append(grasp._bench_detect_refine(det, ref, f0.bgr, f0.depth, f0.camera, 1)[0])
    detect_refine = {"frame": "gqcnn_primesense/clutter/color_0", "runs": a.runs, "python_median_s": median(py),
                     "cpp_median_s": median(cpp), "ratio": median(py) / median(cpp)}

    cornell = os.path.join(a.shared, "cornell", "01")
    loop_s, cmd_s, n, same = [], [], 0, True
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(a.loops):
            t = time.perf_counter()
            ds = grasp.load_dataset(cornell)
            d = grasp.Detector()
            images = []
            for s in ds.samples:
                bgr, depth = s.read()
                images.append(d.detect(bgr, depth, id=s.id))
            preds = grasp.Predictions(images)
            loop_s.append(time.perf_counter() - t)
            n = len(ds.samples)
            out = os.path.join(tmp, "d.json")
            t = time.perf_counter()
            subprocess.run([a.grasp_exe, "detect", "--dataset", cornell, "--out", out], check=True,
                           capture_output=True)
            cmd_s.append(time.perf_counter() - t)
            with open(out) as fh:
                same = same and json.load(fh) == preds.to_dict()  # every loop's
    dataset_loop = {"dataset": "cornell/01", "frames": n, "loops": a.loops, "python_median_s": median(loop_s),
                    "command_median_s": median(cmd_s), "ratio": median(loop_s) / median(cmd_s),
                    "same_predictions": same}

    seq, par, alone = [], [], [[], []]
    for _ in range(a.runs):
        t = time.perf_counter()
        for i, f in enumerate(frames):
            alone[i].append(py_once(f))
        seq.append(time.perf_counter() - t)
        t = time.perf_counter()
        th = [threading.Thread(target=py_once, args=(f,)) for f in frames]
        for x in th:
            x.start()
        for x in th:
            x.join()
        par.append(time.perf_counter() - t)
    threads = {"frames": 2, "omp_threads": int(os.environ["OMP_NUM_THREADS"]), "runs": a.runs,
               "sequential_median_s": median(seq), "two_threads_median_s": median(par),
               "ratio": median(par) / median(seq), "frame_medians_s": [median(x) for x in alone],
               # The best two threads can do: the longer frame's time over both frames' (perfect scaling).
               "ideal_ratio": max(median(x) for x in alone) / sum(median(x) for x in alone)}

    doc = {"format": "grasp-bench-python/1", "version": grasp.__version__, "cpus": os.cpu_count(),
           "detect_refine": detect_refine, "dataset_loop": dataset_loop, "threads": threads}
    text = json.dumps(doc, indent=1)
    print(text)
    if a.out:
        tmp = a.out + ".tmp"
        with open(tmp, "w") as fh:
            fh.write(text + "\n")
        os.replace(tmp, a.out)


if __name__ == "__main__":
    sys.exit(main())
