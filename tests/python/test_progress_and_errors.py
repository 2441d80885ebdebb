#!/usr/bin/env python3
"""The Python module's long calls with a progress callable, and its errors (docs/python.md):

* prepare, biaxial and campaign call the callable with a dict per event; an exception it raises
  stops the run as a signal would (a biaxial test and a campaign's runs keep their checkpoints and
  resume from them; the preparation writes nothing) and is raised by the call; the next call runs;
* a failed run raises RuntimeError with its cause, a campaign with failed runs RuntimeError naming
  how many;
* a wrong type raises TypeError, a wrong value or shape ValueError naming the argument, an input
  error in a file ValueError with file:line:column.

    PYTHONPATH=build/python python3 tests/python/test_progress_and_errors.py SOURCE_DIR
"""
import json
import os
import re
import shutil
import sys
import tempfile

import numpy as np

import bondlab

source = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else ".")
config = os.path.join(source, "data", "dem", "paper.toml")
SMALL = ["sample.n_discs=120", "sample.width=0.06", "preparation.layers=2"]
STRAIN = 0.004
TEST = [f"biaxial.max_axial_strain={STRAIN}", "biaxial.checkpoint_every=200"]
work = tempfile.mkdtemp(prefix="bondlab-python-progress-")
failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
    print(("ok   " if condition else "FAIL ") + what)


def raises(call, kind, pattern, what):
    """call() raises `kind` whose message matches `pattern`."""
    try:
        call()
    except kind as error:
        check(re.search(pattern, str(error), re.S) is not None, f"{what}: {kind.__name__} '{str(error)[:160]}'")
        return error
    except Exception as error:  # noqa: BLE001 - the wrong kind is the failure reported
        check(False, f"{what}: {type(error).__name__} instead of {kind.__name__}: {str(error)[:160]}")
        return None
    check(False, f"{what}: nothing raised")
    return None


class Stop(Exception):
    """What the callables below raise."""


# ---- prepare: a dict per stage; raising stops it, nothing written; the next call runs
sample = os.path.join(work, "sample.h5")
stages = []


def stop_at_once(info):
    stages.append(info)
    raise Stop("enough")


raises(lambda: bondlab.prepare(sample, config=config, set=SMALL, progress=stop_at_once), Stop, "enough",
       "prepare: the callable's exception")
check(len(stages) == 1 and stages[0]["stage"] == "prepare" and "message" in stages[0],
      f"prepare: called once with the stage's dict, not again after it raised ({stages})")
check(not os.path.exists(sample), "prepare: a stopped preparation writes no sample")
stages = []
discs = bondlab.prepare(sample, config=config, set=SMALL, progress=lambda info: stages.append(info["message"]))
check(discs == 120 and os.path.exists(sample), f"prepare after a stop runs: {discs} discs")
check(len(stages) >= 3 and stages[-1].startswith("prepared"), f"prepare: its stages reported ({len(stages)})")

# ---- biaxial: a dict per record; raising keeps the checkpoint, resume=True gives the same test
reference = bondlab.biaxial(sample, os.path.join(work, "reference"), sigma3=100e3, rtb=1000.0, set=TEST)
records = []


def stop_halfway(info):
    records.append(info)
    if not info["consolidating"] and info["axial_strain"] > STRAIN / 2:
        raise Stop("halfway")


out = os.path.join(work, "stopped")
error = raises(lambda: bondlab.biaxial(sample, out, sigma3=100e3, rtb=1000.0, set=TEST, progress=stop_halfway),
               Stop, "halfway", "biaxial: the callable's exception")
check(error is not None and any("checkpoint" in n for n in getattr(error, "__notes__", [])),
      f"biaxial: the exception's note says where it stopped ({getattr(error, '__notes__', None)})")
check(set(records[-1]) >= {"axial_strain", "q", "steps", "consolidating", "target_strain", "broken"},
      f"biaxial: the record's dict ({sorted(records[-1])})")
check(records[-1]["target_strain"] == STRAIN, "biaxial: target strain reported")
check(os.path.exists(os.path.join(out, "checkpoint.h5")), "biaxial: the checkpoint is kept")
check(not os.path.exists(os.path.join(out, "results.h5")), "biaxial: no results from a stopped test")
resumed = bondlab.biaxial(sample, out, sigma3=100e3, rtb=1000.0, set=TEST, resume=True)
check(np.array_equal(resumed["q"], reference["q"]) and np.array_equal(resumed["axial_strain"],
                                                                      reference["axial_strain"]),
      "biaxial: the resumed test is the uninterrupted one, record for record")
check(not os.path.exists(os.path.join(out, "checkpoint.h5")), "biaxial: the checkpoint goes once it is done")
raises(lambda: bondlab.biaxial(sample, out, progress=5), TypeError, "progress", "biaxial: progress=5")

# ---- a failed run: RuntimeError with its cause
raises(lambda: bondlab.biaxial(sample, os.path.join(work, "failed"), sigma3=100e3, rtb=1000.0,
                               set=TEST + ["equilibrium.max_steps=200"]),
       RuntimeError, "consolidation did not reach equilibrium", "biaxial: a run that fails")

# ---- campaign: events with the tally; raising stops the runs with checkpoints, rerunning resumes
campaign_file = os.path.join(work, "small.toml")
with open(campaign_file, "w") as f:
    f.write(f'format = "bondlab-campaign/1"\n[sample]\nconfig = {json.dumps(config)}\nset = {json.dumps(SMALL)}\n'
            f'seeds = [3]\n[run]\nrtb = "1kN"\nset = {json.dumps(TEST)}\n'
            '[[axis]]\nkey = "sigma3"\nvalues = ["50kPa", "100kPa"]\n')
events = []


def stop_in_second_run(info):
    events.append(info)
    if info["event"] == "step" and info["index"] == 1 and info["axial_strain"] > STRAIN / 2:
        raise Stop("second run")


campaign_out = os.path.join(work, "campaign")
raises(lambda: bondlab.campaign(campaign_file, campaign_out, progress=stop_in_second_run), Stop, "second run",
       "campaign: the callable's exception")
kinds = [e["event"] for e in events] or ["none"]
check(kinds[0] == "started" and "finished" in kinds and kinds[-1] == "step",
      f"campaign: started, steps, finished, then the stop ({sorted(set(kinds))})")
first_done = next((e for e in events if e["event"] == "finished"), {})
check(first_done["done"] == 1 and first_done["to_run"] == 2 and first_done["failed"] == 0,
      f"campaign: the tally at the first run's end ({first_done})")
run_dirs = sorted(os.listdir(os.path.join(campaign_out, "runs")))
stopped_dir = os.path.join(campaign_out, "runs", events[-1]["run"] if events else "none")
check(os.path.exists(os.path.join(stopped_dir, "checkpoint.h5")), f"campaign: the stopped run kept its checkpoint")
check(not os.path.exists(os.path.join(stopped_dir, "campaign_run.json")), "campaign: the stopped run has no marker")
again = []
outcome = bondlab.campaign(campaign_file, campaign_out, progress=again.append)
check(outcome["finished_before"] == 1 and outcome["ran"] == 1 and outcome["failed"] == 0,
      f"campaign: rerun resumes the stopped run only ({ {k: v for k, v in outcome.items() if k != 'report'} })")
marker = json.load(open(os.path.join(stopped_dir, "campaign_run.json")))
check(marker["status"] == "done" and marker["resumed"], f"campaign: the run resumed from its checkpoint ({marker['status']}, resumed {marker['resumed']})")
check(again[-1]["event"] == "finished" and again[-1]["finished_before"] == 1, "campaign: the rerun's tally")
runs = bondlab.read_campaign(os.path.join(campaign_out, "campaign.h5"))
check(len(runs) == 2, f"campaign: both runs collected ({list(runs)})")
raises(lambda: bondlab.campaign(campaign_file, campaign_out, progress="yes"), TypeError, "progress",
       "campaign: progress='yes'")

# A campaign with failed runs: RuntimeError naming how many, and why.
failing = os.path.join(work, "failing.toml")
with open(failing, "w") as f:
    f.write(open(campaign_file).read().replace('"biaxial.checkpoint_every=200"',
                                               '"biaxial.checkpoint_every=200", "equilibrium.max_steps=200"'))
raises(lambda: bondlab.campaign(failing, os.path.join(work, "failing")), RuntimeError,
       r"2 of 2 runs failed.*consolidation did not reach equilibrium", "campaign: runs that fail")

# ---- wrong types, values and shapes; input errors with file:line:column
law = bondlab.Law.paper_rod()
raises(lambda: bondlab.biaxial(sample, out, sigma3="100kPa"), TypeError, "sigma3", "biaxial: sigma3 as text")
raises(lambda: bondlab.calibrate(42), TypeError, "data: expected a CSV path", "calibrate: data=42")
raises(lambda: bondlab.rod_suite(law, samples=3), ValueError, "samples", "rod_suite: samples=3")
columns = {"test_id": ["t1"] * 4, "test_type": ["tension"] * 4, "normal_force_N": [0.0] * 4,
           "displacement_m": [0.0, 1e-6, 2e-6, 3e-6], "force_N": np.zeros((2, 2))}
raises(lambda: bondlab.calibrate(columns), ValueError, r"data\['force_N'\]: expected a one-dimensional",
       "calibrate: a 2-D column")
columns["force_N"] = [0.0, 1.0, 2.0]
raises(lambda: bondlab.calibrate(columns), ValueError, r"data\['force_N'\]: 3 values, but test_id has 4",
       "calibrate: a column of another length")
columns["force_N"] = [0.0, 1.0, 2.0, 3.0]
del columns["test_type"]
raises(lambda: bondlab.calibrate(columns), ValueError, r"missing column 'test_type'", "calibrate: a missing column")
raises(lambda: bondlab.campaign(campaign_file, campaign_out, jobs=0), ValueError, "jobs", "campaign: jobs=0")
bad = os.path.join(work, "bad.toml")
with open(bad, "w") as f:
    f.write('format = "bondlab-campaign/1"\n[sample]\nseeds = [1, "two"]\n')
raises(lambda: bondlab.campaign(bad, os.path.join(work, "bad")), ValueError, re.escape(bad) + r":\d+:\d+",
       "campaign: a malformed campaign file names file:line:column")
rod_csv = os.path.join(work, "rod.csv")
with open(rod_csv, "w") as f:
    f.write("test_id,test_type,normal_force_N,displacement_m,force_N\nt1,tension,0,0,0\nt1,tension,0,1e-6,abc\n")
raises(lambda: bondlab.calibrate(rod_csv), ValueError, re.escape(rod_csv) + r":3:\d+",
       "calibrate: a malformed rod CSV names file:line:column")

shutil.rmtree(work, ignore_errors=True)
if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("progress callables and errors: ok")
