"""The grasp toolkit from Python: detect, refine and plan robotic grasps on RGB-D frames, calibrate a camera to an
arm, read the datasets and score them with the Cornell rectangle metric.

The functions are the C++ libraries the `grasp` command calls, with the same defaults: ``grasp.detect(...)`` is
``grasp detect``, ``grasp.refine(...)`` is ``grasp refine`` and so on, each returning what the command writes
(``to_dict()`` equals the command's JSON). For frames in memory, ``grasp.Detector`` and ``grasp.Refiner`` load their
model and options once and take NumPy arrays (colour HxWx3 uint8 BGR, depth HxW float32 metres) without copying
them; they release the GIL while they work, so threads run in parallel. Errors are ``grasp.InputError`` (bad input,
the message names the file or parameter), ``grasp.NotObservableError``, ``grasp.OutputError`` and
``grasp.NotBuiltError``. See docs/python.md.
"""
import os as _os

from ._grasp import *  # noqa: F401,F403
from ._grasp import __version__, built_with_network, source_data_dir as _source_data_dir
from ._grasp import (Error, InputError, NotObservableError, OutputError, NotBuiltError)  # noqa: F401
from ._grasp import _bench_detect_refine, _colour_view_address, _depth_view_address  # noqa: F401


def data_dir():
    """Where the shipped data is (the REM model, the example calibration, the grippers, the scenes): the
    GRASP_DATA_DIR environment variable, else <prefix>/share/grasp/data beside an installed module, else the
    source tree's data/ (the build tree's module)."""
    env = _os.environ.get("GRASP_DATA_DIR")
    if env:
        return env
    here = _os.path.dirname(_os.path.abspath(__file__))
    # <prefix>/lib/python3/dist-packages/grasp -> <prefix>/share/grasp/data
    installed = _os.path.normpath(_os.path.join(here, "..", "..", "..", "..", "share", "grasp", "data"))
    if _os.path.isdir(installed):
        return installed
    return _source_data_dir


def shipped_model():
    """The shipped REM model file (what grasp.Detector() runs by default)."""
    return _os.path.join(data_dir(), "models", "rem", "model.pt")


def shipped_calibration():
    """The shipped example eye-to-hand calibration of the Dobot Magician (grasp demo's)."""
    return _os.path.join(data_dir(), "calibration", "dobot_eye_to_hand.json")
