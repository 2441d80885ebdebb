#!/usr/bin/env python3
"""Laws and rod tests from Python (docs/python.md): build, save and load a law, extend it with an
effect, run the paper's rod-test suite, and check the shear peaks against Eq. 1 in closed form.

    PYTHONPATH=build/python python3 examples/python/laws_and_rod_tests.py
"""
import math
import os
import sys
import tempfile

import numpy as np

import bondlab

law = bondlab.Law.paper_rod()
p = law.parameters
print(law)

# The suite: tension, compression, shear at F_n = 0, 2, 4, 6, 8 kN, as numpy arrays.
suite = bondlab.rod_suite(law, samples=500)
assert [t["test_id"] for t in suite] == ["T1", "C1", "S1", "S2", "S3", "S4", "S5"], [t["test_id"] for t in suite]
for test in suite:
    assert isinstance(test["force"], np.ndarray) and test["force"].shape == test["displacement"].shape
    if test["type"] != "shear":
        continue
    # Eq. 1: R_sb = R_s0 (1 + m F_n / R_tb)^n. The curve is sampled: its largest force lies within one
    # increment's force, k_s * du, below the strength.
    f_n = test["normal_force"]
    strength = p["R_s0"] * (1 + p["m"] * f_n / p["R_tb"]) ** p["n"]
    step = p["k_s"] * np.diff(test["displacement"]).max()
    peak = test["force"].max()
    assert strength - step <= peak <= strength * (1 + 1e-12), (test["test_id"], peak, strength, step)
    # After the failure the contact slides at mu F_n (Coulomb).
    assert abs(test["force"][-1] - p["mu"] * f_n) <= 1e-9 * max(1.0, p["mu"] * f_n), test["force"][-1]
    print(f"{test['test_id']}: peak {peak / 1e3:.4f} kN, Eq. 1 {strength / 1e3:.4f} kN")

# One test: tension to 0.05 mm; the tensile strength R_tb is reached at R_tb / k_t.
t = bondlab.rod_test(law, "tension", max_displacement=5e-5, samples=1000)
assert abs(t["peak_force"] - p["R_tb"]) <= p["k_t"] * 5e-8, t["peak_force"]
assert t["failure"] == "broken_tension", t["failure"]

# Build from parameters, save, load: the parameters round-trip exactly.
mine = bondlab.Law(name="mine", **dict(p, R_tb=1500.0))
with tempfile.TemporaryDirectory() as work:
    path = os.path.join(work, "law.toml")
    mine.save(path)
    again = bondlab.Law.load(path)
    assert again.parameters == mine.parameters, (again.parameters, mine.parameters)

    # A malformed law file: ValueError naming file:line:column.
    bad = os.path.join(work, "bad.toml")
    with open(bad, "w") as f:
        f.write('format = "bondlab-law/1"\nname = "x"\n[parameters]\nk_t_N_per_m = "soft"\n')
    try:
        bondlab.Law.load(bad)
        sys.exit("a malformed law file was accepted")
    except ValueError as error:
        assert "bad.toml:4:" in str(error), str(error)
        print("malformed law file:", error)

# Effects: list them, extend the law with one. The base law drops to mu F_n at the peak; with shear
# softening the force falls over a slip instead, so after the peak it is never below the base law's.
names = [e["name"] for e in bondlab.effects()]
assert "shear_softening" in names, names
soft = law.with_effect("shear_softening")
assert "shear_softening" in soft.effects and not law.effects
s3 = [t for t in bondlab.rod_suite(soft) if t["test_id"] == "S3"][0]
s3_base = [t for t in suite if t["test_id"] == "S3"][0]
after = s3_base["displacement"] > s3_base["peak_displacement"] * 1.05
assert np.all(s3["force"][after] >= s3_base["force"][after] - 1e-6), "softening lowered the post-peak force"
assert np.any(s3["force"][after] > s3_base["force"][after] + 1.0), "softening changed nothing"

# Bad arguments: TypeError for a wrong type, ValueError naming the argument for a wrong value.
for call, expected in [(lambda: bondlab.rod_suite("paper-rod"), TypeError),
                       (lambda: bondlab.rod_test(law, "twist", max_displacement=1e-4), ValueError),
                       (lambda: bondlab.Law(k_t=-1.0), ValueError),
                       (lambda: law.with_effect("no_such_effect"), ValueError)]:
    try:
        call()
        sys.exit(f"expected {expected.__name__}")
    except expected as error:
        print(f"{expected.__name__}: {error}".splitlines()[0])
print("laws and rod tests: ok")
