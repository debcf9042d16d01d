"""Fixtures of the module's tests: the `grasp` command they compare each binding with (GRASP_EXE, set by the
ctest entry), the source tree and the real recorded data (GRASP_SHARED_DATA; tests needing it skip without it)."""
import json
import os
import pathlib
import subprocess

import pytest

import grasp

SRC = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def exe():
    path = os.environ.get("GRASP_EXE")
    if not path or not os.path.exists(path):
        pytest.skip("GRASP_EXE (the grasp command to compare with) not set")
    return path


@pytest.fixture(scope="session")
def src():
    return SRC


@pytest.fixture(scope="session")
def shared():
    path = pathlib.Path(os.environ.get("GRASP_SHARED_DATA", SRC.parent / "shared" / "data"))
    if not path.is_dir():
        pytest.skip(f"the real recorded data is not at {path} (GRASP_SHARED_DATA)")
    return path


@pytest.fixture(scope="session")
def run(exe):
    """Runs `grasp ARGS...`, failing the test with its stderr when it fails; returns the completed process."""
    def go(*args, check=True):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            pytest.fail(f"grasp {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}")
        return p
    return go


def load_json(path):
    with open(path) as f:
        return json.load(f)


# What the formats record of the time a step took (the refiner's report "ms"): it differs between any two runs.
TIMINGS = ("ms",)


def without_timings(d):
    if isinstance(d, dict):
        return {k: without_timings(v) for k, v in d.items() if k not in TIMINGS}
    if isinstance(d, list):
        return [without_timings(v) for v in d]
    return d


def assert_close(a, b, tol=1e-12, where="$"):
    """Equal JSON values but for the timings, numbers within `tol` (relative to their size, at least absolute)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and set(a) == set(b), f"{where}: keys {sorted(a)} vs {sorted(b) if isinstance(b, dict) else b}"
        for k in a:
            if k not in TIMINGS:
                assert_close(a[k], b[k], tol, f"{where}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), f"{where}: lengths differ"
        for i, (x, y) in enumerate(zip(a, b)):
            assert_close(x, y, tol, f"{where}[{i}]")
    elif isinstance(a, float) or isinstance(b, float):
        assert isinstance(b, (int, float)) and abs(a - b) <= tol * max(1.0, abs(a), abs(b)), f"{where}: {a} vs {b}"
    else:
        assert a == b, f"{where}: {a!r} vs {b!r}"


@pytest.fixture(scope="session")
def network():
    if not grasp.built_with_network:
        pytest.skip("the module was built without the network")
