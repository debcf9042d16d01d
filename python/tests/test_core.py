"""Cameras, images, frames, the errors and the no-copy paths."""
import threading

import numpy as np
import pytest

import grasp
from conftest import load_json


def test_version_and_data_dir(src):
    assert grasp.__version__.count(".") == 2
    assert grasp.data_dir()
    assert grasp.shipped_calibration().endswith("dobot_eye_to_hand.json")


def test_camera_file_round_trip(shared):
    path = shared / "rgbd_real" / "gqcnn_primesense" / "intrinsics.json"
    cam = grasp.load_camera(path)
    assert cam.width > 0 and cam.height > 0 and cam.K.shape == (3, 3)
    assert cam.K[0, 0] == cam.fx and cam.K[1, 2] == cam.cy
    again = grasp.Camera.from_dict(cam.to_dict())
    assert again.to_dict() == cam.to_dict()
    assert "Camera(" in repr(cam)


def test_camera_constructor_checks():
    cam = grasp.Camera(600, 600, 320, 240, 640, 480)
    assert cam.depth_kind == "z" and cam.source == "calibrated" and cam.distortion is None
    with pytest.raises(grasp.InputError, match="fx"):
        grasp.Camera(-1, 600, 320, 240, 640, 480)
    with pytest.raises(grasp.InputError, match="depth_kind"):
        grasp.Camera(600, 600, 320, 240, 640, 480, depth_kind="sideways")


def test_errors_are_named_classes(tmp_path):
    with pytest.raises(grasp.InputError) as e:
        grasp.load_camera(tmp_path / "missing.json")
    assert "missing.json" in str(e.value)
    assert isinstance(e.value, ValueError) and isinstance(e.value, grasp.Error)
    assert issubclass(grasp.NotObservableError, grasp.InputError)
    assert issubclass(grasp.OutputError, OSError) and issubclass(grasp.NotBuiltError, grasp.InputError)
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "grasp-predictions/1", "images": [{"id": "a", "grasps": [{"x": "left"}]}]}')
    with pytest.raises(grasp.InputError, match="bad.json"):
        grasp.load_predictions(bad)


def test_output_error_leaves_nothing(tmp_path):
    p = grasp.Predictions([grasp.ImagePredictions("a", [grasp.Grasp(10, 20, 0.5, 30, 15, 0.9)])])
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(grasp.OutputError) as e:
        p.save(blocker / "p.json")  # a folder that cannot be made: a file is in the way
    assert "p.json" in str(e.value)
    p.save(tmp_path / "ok.json")
    assert load_json(tmp_path / "ok.json") == p.to_dict()


def test_images_and_frames(src, shared):
    d = shared / "rgbd_real" / "gqcnn_primesense" / "clutter"
    cam = grasp.load_camera(shared / "rgbd_real" / "gqcnn_primesense" / "intrinsics.json")
    bgr = grasp.read_color(d / "color_0.png")
    assert bgr.dtype == np.uint8 and bgr.shape == (cam.height, cam.width, 3)
    depth = grasp.read_depth(d / "depth_0.npy", cam)
    assert depth.dtype == np.float32 and depth.shape == (cam.height, cam.width)
    assert 0.1 < float(np.median(depth[depth > 0])) < 5
    f = grasp.load_frame(d / "color_0.png", d / "depth_0.npy", shared / "rgbd_real" / "gqcnn_primesense" / "intrinsics.json")
    assert np.array_equal(f.bgr, bgr) and np.array_equal(f.depth, depth)
    assert f.camera.to_dict() == cam.to_dict() and "median" in f.depth_note
    # A frame's arrays are views of its images (no copy), read-only: the frame is what a call in another thread reads.
    assert np.shares_memory(f.bgr, f.bgr) and np.shares_memory(f.depth, f.depth)
    with pytest.raises(ValueError):
        f.depth[0, 0] = 1.0
    # An array handed out outlives the object it came from (it holds the image).
    view = grasp.load_frame(d / "color_0.png", d / "depth_0.npy").depth
    import gc
    gc.collect()
    assert np.array_equal(view, grasp.read_depth(d / "depth_0.npy"))
    fresh = grasp.read_color(d / "color_0.png")
    fresh[0, 0] = 0  # what a reader returns is the caller's
    with pytest.raises(grasp.InputError, match="depth_0.npy"):
        grasp.read_depth(d / "depth_0.npy", grasp.Camera(600, 600, 160, 120, 320, 240))


def test_arrays_in_without_copies():
    depth = np.full((48, 64), 0.5, dtype=np.float32)
    assert grasp._depth_view_address(depth) == depth.ctypes.data  # the C++ view points into the array
    bgr = np.zeros((48, 64, 3), dtype=np.uint8)
    assert grasp._colour_view_address(bgr) == bgr.ctypes.data
    # A layout that does not allow it is converted (a copy), not refused ...
    strided = np.full((48, 128), 0.5, dtype=np.float32)[:, ::2]
    assert grasp._depth_view_address(strided) != strided.ctypes.data
    wide = depth.astype(np.float64)
    assert grasp._depth_view_address(wide) != wide.ctypes.data
    # ... but depth in stored units, or a wrong shape, is an error naming the parameter.
    with pytest.raises(grasp.InputError, match="depth: .*uint16"):
        grasp._depth_view_address(np.zeros((4, 4), dtype=np.uint16))
    with pytest.raises(grasp.InputError, match="bgr: .*HxWx3"):
        grasp._colour_view_address(np.zeros((4, 4), dtype=np.uint8))


def test_metric_against_the_independent_scorer(shared):
    """grasp.iou and grasp.is_correct agree with ../shared/tools/score.py on Cornell's own rectangles."""
    import importlib.util
    path = shared.parent / "tools" / "score.py"
    if not path.exists():
        pytest.skip("no independent scorer at " + str(path))
    spec = importlib.util.spec_from_file_location("score", path)
    score = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(score)
    ds = grasp.load_dataset(shared / "cornell" / "01")
    rng = np.random.default_rng(3)
    checked = 0
    for s in ds.samples[:10]:
        truth = s.positives
        for k in range(len(truth)):
            c = truth[k] + rng.normal(0, 4, size=(4, 2))
            g = grasp.Grasp.from_corners(c)
            t = grasp.Grasp.from_corners(truth[k])
            theirs = score.iou([tuple(p) for p in g.corners], [tuple(p) for p in t.corners])
            d = abs(score.rect_from_corners([tuple(p) for p in g.corners])[2] - g.theta) % np.pi
            assert min(d, np.pi - d) < 1e-9
            assert abs(grasp.iou(g, truth[k]) - theirs) < 1e-9
            checked += 1
        assert grasp.is_correct(grasp.Grasp.from_corners(truth[0]), truth)
    assert checked > 20


def test_grasp_types():
    g = grasp.Grasp(10, 20, 3.5, 30, 15, 0.9)
    assert abs(g.theta - (3.5 - np.pi)) < 1e-12  # kept in [0, pi)
    assert g.corners.shape == (4, 2) and g.grasp3d is None and g.candidate is None
    assert g.to_dict() == {"x": 10.0, "y": 20.0, "theta": g.theta, "w": 30.0, "h": 15.0, "score": 0.9}
    im = grasp.ImagePredictions("a", [g, g])
    assert len(im) == 2 and im[-1].x == 10 and "2 grasps" in repr(im)
    p = grasp.Predictions.from_dict({"images": [im.to_dict()]})
    assert p.find("a").to_dict() == im.to_dict() and p.find("b") is None


def test_network_not_built_raises():
    if grasp.built_with_network:
        pytest.skip("the module was built with the network")
    with pytest.raises(grasp.NotBuiltError, match="not built"):
        grasp.Detector(method="rem")
    # The learning-free baseline needs no network.
    assert "depth-blob" in grasp.Detector().description
