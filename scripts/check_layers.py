#!/usr/bin/env python3
"""Checks the library layering (README, "The libraries"): every #include <grasp/X/...> in a library's folder names
a library that library may use; and JSON stays at the boundary: nlohmann is included only by the `*_io` files and
core/json* (in the libraries and apps/; tests and fuzz harnesses may include it). Prints each violation; exits 1
when there is one. Usage: check_layers.py [ROOT]"""
import pathlib, re, sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
# What each library may include (itself and everything below it, transitively).
direct = {
    "core": [], "detect": ["core"], "detect/net": ["detect"], "sim": ["detect", "calibrate"], "refine": ["detect"],
    "kinematics": ["core"], "calibrate": ["core", "kinematics"], "pipeline": ["refine", "calibrate", "detect", "sim"], "bench": ["pipeline"], "arm": ["calibrate", "pipeline"],
}
def closure(lib, seen=None):
    seen = set() if seen is None else seen
    for d in direct[lib]:
        if d not in seen:
            seen.add(d)
            closure(d, seen)
    return seen | {lib}
bad = 0
for lib in direct:
    allowed = closure(lib)
    folder = root / lib
    for f in sorted(folder.glob("*.h")) + sorted(folder.glob("*.cc")):
        for n, line in enumerate(f.read_text().splitlines(), 1):
            m = re.match(r'\s*#\s*include\s*[<"]grasp/([a-z_]+)/(net/)?', line)
            if not m:
                continue
            target = m.group(1) + ("/net" if m.group(2) else "")
            if target not in allowed:
                print(f"{f.relative_to(root)}:{n}: {lib} may not include grasp/{target}: {line.strip()}")
                bad += 1
json_bad = 0
for folder in list(direct) + ["apps"]:
    for f in sorted((root / folder).glob("*.h")) + sorted((root / folder).glob("*.cc")):
        rel = f.relative_to(root).as_posix()
        if f.stem.endswith("_io") or rel.startswith("core/json"):
            continue
        for n, line in enumerate(f.read_text().splitlines(), 1):
            if re.match(r'\s*#\s*include\s*[<"]nlohmann/', line):
                print(f"{rel}:{n}: nlohmann outside an *_io file: {line.strip()}")
                json_bad += 1
print(f"layering: {bad} violation(s); JSON outside the *_io files: {json_bad}")
bad += json_bad
sys.exit(1 if bad else 0)
