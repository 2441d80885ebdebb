#!/usr/bin/env python3
"""Calibrate and diagnose rod data from Python (docs/python.md): a CSV path, or the same data as
numpy arrays; fitted parameters with 95 % intervals, the verdict and the ranking as Python objects.

    PYTHONPATH=build/python python3 examples/python/calibrate_and_diagnose.py SOURCE_DIR
"""
import csv
import os
import sys
import tempfile

import numpy as np

import bondlab

source = sys.argv[1] if len(sys.argv) > 1 else "."
data = os.path.join(source, "data", "rod", "base_law_paper_values.csv")

# data/rod/base_law_paper_values.csv was drawn from the paper's rod law with 1 % specimen scatter
# and measurement noise (data/rod/README.md): every identified parameter's 95 % interval covers
# its true value, and the diagnosis must name no missing effect.
truth = bondlab.Law.paper_rod().parameters
fit = bondlab.calibrate(data)
for name, estimate in fit["parameters"].items():
    print(f"{name:5s} {estimate['value']:.6g} {estimate['unit']:5s} 95 %: {estimate['ci95']}  {estimate['note']}")
    if estimate["identified"] and estimate["ci95"] is not None:
        low, high = estimate["ci95"]
        assert low <= truth[name] <= high, (name, truth[name], estimate["ci95"])
assert isinstance(fit["law"], bondlab.Law)

# The same data as columns (numpy arrays): the same fit.
with open(data, newline="") as f:
    rows = list(csv.DictReader(r for r in f if not r.startswith("#")))
columns = {key: np.array([float(r[key]) for r in rows]) for key in ("normal_force_N", "displacement_m", "force_N")}
columns["test_id"] = [r["test_id"] for r in rows]
columns["test_type"] = [r["test_type"] for r in rows]
again = bondlab.calibrate(columns)
for name, estimate in fit["parameters"].items():
    assert again["parameters"][name]["value"] == estimate["value"], name

# Wrong shapes and types name the argument.
try:
    bondlab.calibrate(dict(columns, force_N=columns["force_N"][:-1]))
    sys.exit("columns of different lengths were accepted")
except ValueError as error:
    assert "force_N" in str(error), str(error)
try:
    bondlab.calibrate(42)
    sys.exit("a number was accepted as data")
except TypeError as error:
    assert "data" in str(error), str(error)

# A malformed CSV: ValueError with file:line:column.
with tempfile.TemporaryDirectory() as work:
    bad = os.path.join(work, "bad.csv")
    with open(bad, "w") as f:
        f.write("test_id,test_type,normal_force_N,displacement_m,force_N\nS1,shear,0,0,0\nS1,shear,0,1e-6,abc\n")
    try:
        bondlab.diagnose(bad)
        sys.exit("a malformed CSV was accepted")
    except ValueError as error:
        assert "bad.csv:3:" in str(error), str(error)

    # The diagnosis, with its HTML report.
    page = os.path.join(work, "diagnosis.html")
    d = bondlab.diagnose(data, html=page)
    print("verdict:", d["verdict"])
    assert d["missing_effects"] == [], d["missing_effects"]
    assert "No missing effect" in d["verdict"], d["verdict"]
    # Every effect a rod test can show is a candidate, once (those that need the rotation are not).
    ranked = [c["effect"] for c in d["ranking"]]
    rod_effects = [e["name"] for e in bondlab.effects() if e["name"] not in ("bond_rolling", "rolling_friction")]
    assert len(set(ranked)) == len(ranked) and set(ranked) <= set(rod_effects), (ranked, rod_effects)
    assert len(ranked) >= 9, ranked  # the nine built-in rod-test effects at least
    assert not any(c["selected"] for c in d["ranking"])
    assert "No missing effect" in open(page, encoding="utf-8").read()
print("calibrate and diagnose: ok")
