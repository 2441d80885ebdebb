#!/usr/bin/env python3
"""The DEM from Python (docs/python.md): prepare a small sample, run drained biaxial tests as a
forward model that maps a parameter vector to a simulated q–ε_a curve (the callback a calibration
tool such as GrainLearning drives), read results.h5 back, and run a small campaign.

    PYTHONPATH=build/python python3 examples/python/dem_forward_model.py SOURCE_DIR
"""
import json
import os
import shutil
import sys
import tempfile
import threading
import time

import numpy as np

import bondlab

source = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
config = os.path.join(source, "data", "dem", "paper.toml")
# A small sample (200 discs, 80 mm wide) keeps the example to seconds; the paper's is 5,000 discs.
SMALL = ["sample.n_discs=200", "sample.width=0.08", "preparation.layers=2"]
STRAIN = 0.005  # axial strain of each test
GRID = np.linspace(0.0, STRAIN, 26)

work = tempfile.mkdtemp(prefix="bondlab-python-")
sample = os.path.join(work, "sample.h5")
stages = []
discs = bondlab.prepare(sample, config=config, set=SMALL, progress=lambda info: stages.append(info["message"]))
assert discs == 200, discs
# The preparation reports its grading, each layer, the 1D compression and the prepared sample.
assert stages[0].startswith("grading") and stages[-1].startswith("prepared"), stages


def forward_model(theta, tag):
    """theta = [R_tb in N]: the q–ε_a curve of a drained biaxial test at σ3 = 100 kPa, on GRID [Pa]."""
    out = os.path.join(work, f"run_{tag}")
    series = bondlab.biaxial(sample, out, sigma3=100e3, rtb=float(theta[0]),
                             set=[f"biaxial.max_axial_strain={STRAIN}"])
    # The series in memory and the results.h5 on disk are the same run.
    on_disk = bondlab.read_results(os.path.join(out, "results.h5"))
    assert np.array_equal(on_disk["q"], series["q"]) and np.array_equal(on_disk["axial_strain"], series["axial_strain"])
    assert series["axial_strain"][-1] >= STRAIN * (1 - 1e-6), series["axial_strain"][-1]
    return np.interp(GRID, series["axial_strain"], series["q"])


# A GrainLearning-style call: one row of parameters per sample, one simulated curve per row.
thetas = np.array([[0.0], [2000.0]])
curves = np.array([forward_model(theta, k) for k, theta in enumerate(thetas)])
assert curves.shape == (2, GRID.size)
print("q at eps_a = 0.5 %: unbonded", curves[0, -1] / 1e3, "kPa, R_tb 2 kN", curves[1, -1] / 1e3, "kPa")
# Cementation makes the sample stronger (the paper's Fig. 14): the bonded curve lies above.
assert curves[1].max() > curves[0].max(), curves.max(axis=1)

# A run releases the GIL: a Python thread keeps counting while bondlab computes, and the progress
# callback is called on the way.
ticks, progress = [0], []
stop = threading.Event()


def count():
    while not stop.is_set():
        ticks[0] += 1
        time.sleep(0.001)


counter = threading.Thread(target=count)
counter.start()
started = ticks[0]
bondlab.biaxial(sample, os.path.join(work, "run_gil"), sigma3=100e3, rtb=1000.0,
                set=[f"biaxial.max_axial_strain={STRAIN}"],
                progress=lambda info: progress.append((info["axial_strain"], info["q"], info["steps"])))
during = ticks[0] - started
stop.set()
counter.join()
print("counter ticks during the run:", during, "progress calls:", len(progress))
# Held, the thread would get a tick or two in at the call's edges; released, one per millisecond.
assert during >= 5, "the GIL was held during the run"
assert progress and progress[-1][0] > 0.0, progress[-1:]

# Bad input is a ValueError naming the key; a directory that cannot be written too.
try:
    bondlab.biaxial(sample, os.path.join(work, "bad"), sigma3=-5.0)
    sys.exit("a negative sigma3 was accepted")
except ValueError as error:
    print("ValueError:", str(error).splitlines()[0])
try:
    bondlab.prepare(os.path.join(sample, "inside_a_file.h5"), config=config, set=SMALL)
    sys.exit("a sample inside a file was accepted")
except ValueError as error:
    print("ValueError:", str(error).splitlines()[0])

# A campaign of two runs, its campaign.h5 read back.
campaign_file = os.path.join(work, "small.toml")
with open(campaign_file, "w") as f:
    f.write(f'format = "bondlab-campaign/1"\n[sample]\nconfig = {json.dumps(config)}\nset = {json.dumps(SMALL)}\n'
            f'seeds = [3]\n[run]\nrtb = "1kN"\nset = ["biaxial.max_axial_strain={STRAIN}"]\n'
            '[[axis]]\nkey = "sigma3"\nvalues = ["50kPa", "100kPa"]\n')
# progress=True shows the command's display on stderr; a callable gets a dict per event.
events = []
outcome = bondlab.campaign(campaign_file, os.path.join(work, "campaign"), html=os.path.join(work, "campaign.html"),
                           progress=lambda info: events.append(info))
assert outcome["runs"] == 2 and outcome["failed"] == 0, outcome
finished = [e for e in events if e["event"] == "finished"]
assert len(finished) == 2 and finished[-1]["done"] == 2 and finished[-1]["to_run"] == 2, finished
assert any(e["event"] == "step" and e["axial_strain"] > 0 for e in events), "no record reported"
print("campaign progress events:", len(events), "runs finished:", [e["run"] for e in finished])
runs = bondlab.read_campaign(os.path.join(work, "campaign", "campaign.h5"))
assert len(runs) == 2, list(runs)
sigma3 = sorted(run["numbers"]["sigma3_Pa"] for run in runs.values())
assert sigma3 == [50e3, 100e3], sigma3
for name, run in runs.items():
    assert run["series"]["q"].size > 10, name
shutil.rmtree(work)
print("DEM forward model: ok")
