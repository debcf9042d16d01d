"""Each binding against the JSON (or files) its command writes on the same input: identical, or within 1e-12
where floating point may be reordered."""
import filecmp
import json
import threading

import numpy as np
import pytest

import grasp
from conftest import assert_close, load_json, without_timings

GQCNN = "rgbd_real/gqcnn_primesense"


@pytest.fixture(scope="module")
def frame_paths(shared):
    d = shared / GQCNN
    return {"rgb": d / "clutter" / "color_0.png", "depth": d / "clutter" / "depth_0.npy", "camera": d / "intrinsics.json"}


@pytest.fixture(scope="module")
def detected(run, frame_paths, tmp_path_factory):
    out = tmp_path_factory.mktemp("detect") / "det.json"
    run("detect", "--rgb", frame_paths["rgb"], "--depth", frame_paths["depth"], "--camera", frame_paths["camera"],
        "--out", out)
    return out


def test_detect_frame_equals_command(network, detected, frame_paths):
    cmd = load_json(detected)
    assert grasp.detect(**frame_paths).to_dict() == cmd
    det = grasp.Detector()
    assert det.model == grasp.shipped_model() and "shipped REM model" in det.description
    f = grasp.load_frame(frame_paths["rgb"], frame_paths["depth"], frame_paths["camera"])
    assert grasp.Predictions([det.detect_frame(f, id="color_0")]).to_dict() == cmd
    im = det.detect(f.bgr, f.depth, f.camera, id="color_0")
    assert grasp.Predictions([im]).to_dict() == cmd
    assert 0 < len(im) <= 20 and im[0].candidate is not None


def test_detect_options_equal_command(network, run, frame_paths, tmp_path):
    out = tmp_path / "d.json"
    run("detect", "--rgb", frame_paths["rgb"], "--depth", frame_paths["depth"], "--keep", "5", "--pyramid", "1,0.71",
        "--out", out)
    assert grasp.detect(rgb=frame_paths["rgb"], depth=frame_paths["depth"], keep=5, pyramid=[1, 0.71]).to_dict() == load_json(out)
    run("detect", "--rgb", frame_paths["rgb"], "--depth", frame_paths["depth"], "--camera", frame_paths["camera"],
        "--method", "depth-blob", "--out", out)
    assert grasp.detect(**frame_paths, method="depth-blob").to_dict() == load_json(out)
    with pytest.raises(grasp.InputError, match="keep"):
        grasp.Detector(keep=-1)
    with pytest.raises(grasp.InputError, match="--scale and --px-per-m|px-per-m"):
        grasp.detect(**frame_paths, scale=1.5, px_per_m=2000)


def test_detect_dataset_equals_command(network, run, src, tmp_path):
    out = tmp_path / "d.json"
    run("detect", "--dataset", src / "data" / "scenes", "--out", out)
    cmd = load_json(out)
    assert grasp.detect(dataset=src / "data" / "scenes").to_dict() == cmd
    ds = grasp.load_dataset(src / "data" / "scenes")
    det = grasp.Detector()
    assert det.detect_dataset(ds).to_dict() == cmd
    assert grasp.Predictions([det.detect_sample(ds, s) for s in ds.samples]).to_dict() == cmd


def test_refine_equals_command(network, run, detected, frame_paths, tmp_path):
    out = tmp_path / "r.json"
    run("refine", "--in", detected, "--depth", frame_paths["depth"], "--camera", frame_paths["camera"], "--out", out)
    cmd = load_json(out)
    assert_close(grasp.refine(detected, depth=frame_paths["depth"], camera=frame_paths["camera"]).to_dict(), cmd)
    p = grasp.load_predictions(detected)
    assert_close(grasp.refine(p, depth=frame_paths["depth"], camera=frame_paths["camera"]).to_dict(), cmd)
    f = grasp.load_frame(frame_paths["rgb"], frame_paths["depth"], frame_paths["camera"])
    refined = grasp.Refiner().refine(f.depth, f.camera, p.images[0])
    assert_close(refined.to_dict(), cmd)
    assert refined.gripper == grasp.Gripper() and refined.camera.to_dict() == f.camera.to_dict()
    assert any(g.grasp3d.force_closure for g in refined.images[0].grasps)


def test_refine_plan_dataset_equal_commands(run, src, tmp_path):
    """Detection with the baseline (no network needed), refinement of a dataset and the plan, each against its
    command, on the shipped scenes seen from the shipped calibration's camera."""
    scenes, cal = src / "data" / "scenes", grasp.shipped_calibration()
    run("detect", "--dataset", scenes, "--method", "depth-blob", "--out", tmp_path / "d.json")
    assert grasp.detect(dataset=scenes, method="depth-blob").to_dict() == load_json(tmp_path / "d.json")
    run("refine", "--dataset", scenes, "--in", tmp_path / "d.json", "--out", tmp_path / "r.json")
    refined = grasp.refine(tmp_path / "d.json", dataset=scenes)
    assert_close(refined.to_dict(), load_json(tmp_path / "r.json"))
    run("plan", "--calibration", cal, "--in", tmp_path / "r.json", "--out", tmp_path / "t.json")
    cmd = load_json(tmp_path / "t.json")
    assert_close(grasp.plan(tmp_path / "r.json", cal).to_dict(), cmd)
    c = grasp.load_calibration(cal)
    t = grasp.plan(grasp.load_predictions(tmp_path / "r.json"), c, out=tmp_path / "t2.json")
    d = t.to_dict()
    assert d.pop("refined") == "refined" and cmd.pop("refined") == str(tmp_path / "r.json")
    assert_close(d, cmd)
    assert t.planned > 0 and "planned" in repr(t)
    run("plan", "--calibration", cal, "--in", tmp_path / "r.json", "--out", tmp_path / "t3.json", "--lift-mm", "25",
        "--allow-no-force-closure")
    assert_close(grasp.plan(tmp_path / "r.json", cal, lift_mm=25, allow_no_force_closure=True).to_dict(),
                 load_json(tmp_path / "t3.json"))


def test_calibrate_equals_command(run, src, tmp_path):
    rec = src / "data" / "calibration" / "dobot_recording.json"
    run("calibrate", "--recording", rec, "--out", tmp_path / "c.json")
    res = grasp.calibrate(rec, out=tmp_path / "c2.json")
    assert_close(res.calibration.to_dict(), load_json(tmp_path / "c.json"))
    assert filecmp.cmp(tmp_path / "c.json", tmp_path / "c2.json", shallow=False)
    c = res.calibration
    assert c.setup == "eye_to_hand" and c.base_from_camera.shape == (4, 4)
    assert c.stddev and all(v > 0 for v in c.stddev.values())
    assert "stddev" in res.summary


def test_verify_and_plan_poses_equal_commands(run, tmp_path):
    run("synth-recording", "--seed", "21", "--poses", "12", "--out", tmp_path / "h.json")
    run("calibrate", "--recording", tmp_path / "h.json", "--out", tmp_path / "c.json")
    run("calibrate", "verify", "--recording", tmp_path / "h.json", "--calibration", tmp_path / "c.json", "--json",
        tmp_path / "v.json")
    v = grasp.verify_calibration(tmp_path / "h.json", tmp_path / "c.json")
    assert_close(v, load_json(tmp_path / "v.json"))
    assert 0 < v["rms_px"] < 1.5
    run("calibrate", "plan", "--recording", tmp_path / "h.json", "--calibration", tmp_path / "c.json", "--count", "2",
        "--out", tmp_path / "p.json")
    p = grasp.plan_calibration_poses(tmp_path / "h.json", tmp_path / "c.json", count=2)
    assert_close(p, load_json(tmp_path / "p.json"))
    assert len(p["poses"]) == 2


def test_unobservable_recording_raises(run, tmp_path):
    run("synth-recording", "--seed", "21", "--poses", "12", "--no-height", "--out", tmp_path / "noh.json")
    with pytest.raises(grasp.NotObservableError, match="not separately observable"):
        grasp.calibrate(tmp_path / "noh.json", out=tmp_path / "never.json")
    assert not (tmp_path / "never.json").exists()


def test_dataset_split_eval_equal_commands(run, shared, tmp_path):
    cornell = shared / "cornell" / "01"
    run("dataset", "--dataset", cornell, "--json", tmp_path / "ds.json")
    ds = grasp.load_dataset(cornell)
    assert ds.report() == load_json(tmp_path / "ds.json")
    assert len(ds) == len(ds.samples) and ds[0].positives.shape[1:] == (4, 2)
    bgr, depth = ds[0].read()
    assert bgr.shape[:2] == depth.shape and depth.dtype == np.float32
    run("split", "--dataset", cornell, "--split", "object", "--seed", "3", "--out", tmp_path / "split.json")
    assert grasp.make_split(ds, split="object", seed=3) == load_json(tmp_path / "split.json")
    run("gt", "--dataset", cornell, "--rotate", "20", "--out", tmp_path / "gt.json")
    for args, kw in [((), {}), (("--split", "image"), {"split": "image"}),
                     (("--split-file", tmp_path / "split.json"), {"split_file": tmp_path / "split.json"})]:
        run("eval", "--dataset", cornell, "--predictions", tmp_path / "gt.json", *args, "--json", tmp_path / "e.json")
        r = grasp.evaluate(ds, tmp_path / "gt.json", **kw)
        assert r.to_dict() == load_json(tmp_path / "e.json")
        assert grasp.evaluate(ds, grasp.load_predictions(tmp_path / "gt.json"), **kw).to_dict() == r.to_dict()
    assert 0 < r.mean[0] <= 1 and "IoU" in r.table


def test_synth_equals_command(run, tmp_path):
    run("synth", "--out", tmp_path / "a", "--count", "2", "--seed", "5", "--depth-format", "png")
    s = grasp.synth(tmp_path / "b", count=2, seed=5, depth_format="png")
    assert s["scenes"] == 2
    names = sorted(p.name for p in (tmp_path / "a").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "b").iterdir())
    for n in names:
        assert filecmp.cmp(tmp_path / "a" / n, tmp_path / "b" / n, shallow=False), n
    scene = grasp.synth_scene(1, seed=5)
    assert scene.id == "pcd5001"
    assert np.array_equal(scene.bgr, grasp.read_color(tmp_path / "a" / "pcd5001r.png"))
    written = grasp.read_depth(tmp_path / "a" / "pcd5001d.png")  # millimetres in the PNG
    assert np.abs(written - np.round(scene.depth * 1000) / 1000).max() < 1e-6
    ds = grasp.load_dataset(tmp_path / "a")
    assert np.abs(ds.find("pcd5001").positives - scene.positives).max() < 1e-3  # the label file's digits


@pytest.mark.parametrize("method", ["depth-blob", "rem"])
def test_two_threads_give_what_one_does(method, frame_paths, shared):
    if method == "rem" and not grasp.built_with_network:
        pytest.skip("the module was built without the network")
    det, ref = grasp.Detector(method=method), grasp.Refiner()
    frames = [grasp.load_frame(shared / GQCNN / "clutter" / f"color_{i}.png", shared / GQCNN / "clutter" / f"depth_{i}.npy",
                               frame_paths["camera"]) for i in (0, 1)]
    def work(f):
        return without_timings(ref.refine(f.depth, f.camera, det.detect_frame(f)).to_dict())
    alone = [work(f) for f in frames]
    results = [None, None]
    threads = [threading.Thread(target=lambda i=i: results.__setitem__(i, work(frames[i]))) for i in (0, 1)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == alone


def test_keywords_checked_as_the_command_checks_its_options(run, frame_paths, src, tmp_path):
    with pytest.raises(grasp.InputError, match="method"):
        grasp.detect(**frame_paths, method="REM")
    assert run("detect", "--rgb", frame_paths["rgb"], "--depth", frame_paths["depth"], "--method", "REM", "--out",
               tmp_path / "x.json", check=False).returncode != 0
    cal = grasp.shipped_calibration()
    scenes = src / "data" / "scenes"
    refined = grasp.refine(grasp.detect(dataset=scenes, method="depth-blob"), dataset=scenes)
    with pytest.raises(grasp.InputError, match="max_approach_tilt_deg"):
        grasp.plan(refined, cal, max_approach_tilt_deg=90)
    assert grasp.plan(refined, cal, max_approach_tilt_deg=0).grasps > 0  # [0, 90), as --max-approach-tilt-deg
    with pytest.raises(grasp.InputError, match="mu"):
        grasp.Refiner(mu=0)
    with pytest.raises(grasp.InputError, match="thresholds"):
        grasp.evaluate(grasp.load_dataset(scenes), refined, thresholds=[0])


def test_output_error_from_out(frame_paths, tmp_path):
    (tmp_path / "f").write_text("x")
    with pytest.raises(grasp.OutputError, match="d.json"):
        grasp.detect(**frame_paths, method="depth-blob", out=tmp_path / "f" / "d.json")


def test_notes_are_what_the_command_says(run, frame_paths, tmp_path, caplog):
    """What grasp detect prints on stderr is what grasp.detect logs, line for line."""
    p = run("detect", "--rgb", frame_paths["rgb"], "--depth", frame_paths["depth"], "--camera", frame_paths["camera"],
            "--method", "depth-blob", "--out", tmp_path / "d.json")
    with caplog.at_level("INFO", logger="grasp"):
        grasp.detect(**frame_paths, method="depth-blob")
    assert [r.getMessage() for r in caplog.records if r.name == "grasp"] == p.stderr.splitlines()


def test_refine_with_intrinsics_equals_command(run, src, tmp_path):
    scene = src / "data" / "scenes"
    run("detect", "--rgb", scene / "pcd5000r.png", "--depth", scene / "pcd5000d.png", "--method", "depth-blob",
        "--out", tmp_path / "d.json")
    run("refine", "--in", tmp_path / "d.json", "--depth", scene / "pcd5000d.png", "--intrinsics",
        scene / "intrinsics.json", "--out", tmp_path / "r.json")
    assert_close(grasp.refine(tmp_path / "d.json", depth=scene / "pcd5000d.png", intrinsics=scene / "intrinsics.json").to_dict(),
                 load_json(tmp_path / "r.json"))
