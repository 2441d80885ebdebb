#!/usr/bin/env python3
"""Convergence study of the drained biaxial protocol (docs/dem.md, "Convergence").

Runs `bondlab biaxial` on one prepared sample for R_tb = 0 and 2 kN at sigma3 = 50 and 200 kPa with
the default protocol, with half the loading rate (inertial number), with half the local damping and
with half the time step (which changes no physics: it measures the scatter between two runs),
plus the unbonded test at 100 kPa for the Mohr-Coulomb envelope of the unbonded sample, and prints
Markdown tables: the figures of every run, their changes against the default, whether each change
is within tolerance (peak and residual q: 3 %; maximum dilation: 0.1 % strain), and the unbonded
envelope t = c cos(phi) + s sin(phi) fitted by least squares to the peak and the residual strengths.

    scripts/dem_convergence.py [--sample out/paper_sample.h5] [--out out/convergence] [--jobs 2]
                               [--set biaxial.inertial_number=5e-5] [--variants half_rate,half_damping]
                               [--seeds 1,2,3] [--cases 0:200,2:50]

--seeds runs the study on one sample per seed (each prepared with sample.seed=N into OUT/seedN/)
and ends with the mean change of every figure over the samples and its standard error: one
5,000-disc sample scatters by more than the tolerance after the peak, a mean over samples need not.

--set changes the protocol of every run (the study of another default); the halved runs are then
halved from it. The variants perturbed and perturbed_minus (time step longer or shorter by one part
in a million, not run by default) measure the scatter of one test between two trajectories of the
same physics, the floor under every change above; with them, the table of changes says which
changes exceed both the tolerance and that scatter. The variant quarter_rate (a quarter of the
default rate, not run by default) tells whether a change under half the rate goes on (a trend) or
not (scatter). --cases limits the changes run and tabled to some of the four tests (their default
runs, and the unbonded one at 100 kPa, always run: the envelope needs them).

A missing sample is prepared first (`bondlab prepare --config data/dem/paper.toml`). Runs already
complete in OUT (summary.json present) are reused, so an interrupted study continues where it
stopped. Uses only the Python standard library.
"""
import argparse
import concurrent.futures
import json
import math
import os
import subprocess
import sys

TOLERANCE_Q = 0.03  # relative change of peak and residual q
TOLERANCE_DILATION = 0.001  # absolute change of the maximum dilation (strain)
CASES = [(0, 50), (0, 200), (2, 50), (2, 200)]  # (R_tb [kN], sigma3 [kPa]) of the study


def run(cmd, log):
    with open(log, "w") as out:
        return subprocess.run(cmd, stdout=out, stderr=subprocess.STDOUT).returncode


def biaxial(bondlab, sample, out_dir, name, sigma3_kpa, rtb_kn, sets):
    directory = os.path.join(out_dir, name)
    summary = os.path.join(directory, "summary.json")
    if not os.path.exists(summary):
        cmd = [bondlab, "biaxial", "--sample", sample, "--sigma3", f"{sigma3_kpa}kPa", "--rtb", f"{rtb_kn}kN",
               "--out", directory, "--no-progress", "--no-plots", "--set", "dem.threads=1"]
        for s in sets:
            cmd += ["--set", s]
        code = run(cmd, os.path.join(out_dir, name + ".log"))
        if code != 0:
            raise RuntimeError(f"{name}: bondlab biaxial exited with {code} (see {name}.log)")
    with open(summary) as f:
        return json.load(f)


def fit_envelope(points):
    """Least squares t = a + b s; c = a / cos(phi), phi = asin(b). Returns (c, phi_deg)."""
    n = len(points)
    ms = sum(s for s, _ in points) / n
    mt = sum(t for _, t in points) / n
    sxx = sum((s - ms) ** 2 for s, _ in points)
    sxt = sum((s - ms) * (t - mt) for s, t in points)
    b = sxt / sxx
    a = mt - b * ms
    phi = math.asin(max(-1.0, min(1.0, b)))
    return a / math.cos(phi), math.degrees(phi)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser.add_argument("--bondlab", default=os.path.join(root, "build", "bondlab"))
    parser.add_argument("--sample", default=os.path.join(root, "out", "paper_sample.h5"))
    parser.add_argument("--out", default=os.path.join(root, "out", "convergence"))
    parser.add_argument("--jobs", type=int, default=2, help="runs at once (each on one thread)")
    parser.add_argument("--set", action="append", default=[], help="extra override for every run")
    parser.add_argument("--variants", default="half_rate,half_damping,half_time_step",
                        help="comma-separated changes to run against the default (default: the three halvings; "
                             "also perturbed, perturbed_minus)")
    parser.add_argument("--cases", default="0:50,0:200,2:50,2:200",
                        help="comma-separated R_tb[kN]:sigma3[kPa] pairs whose changes are run and "
                             "tabled (the default runs of all four and of R_tb 0 at 100 kPa always run: "
                             "the unbonded envelope needs them)")
    parser.add_argument("--seeds", default="",
                        help="comma-separated sample seeds: the study on one prepared sample per seed "
                             "(OUT/seedN/), then the mean change over the samples with its standard error")
    args = parser.parse_args()
    try:
        args.cases = [tuple(int(v) for v in pair.split(":")) for pair in args.cases.split(",") if pair]
    except ValueError:
        sys.exit(f"--cases: expected R_tb:sigma3 pairs such as 0:200,2:50, got {args.cases!r}")
    unknown_cases = [c for c in args.cases if c not in CASES]
    if unknown_cases or not args.cases:
        sys.exit(f"--cases: expected some of {', '.join(f'{r}:{s}' for r, s in CASES)}")
    if not args.seeds:
        study(args, root, args.sample, args.out)
        return
    seeds = [int(v) for v in args.seeds.split(",") if v]
    per_seed = []
    for seed in seeds:
        print(f"## Sample seed {seed}\n")
        out = os.path.join(args.out, f"seed{seed}")
        per_seed.append(study(args, root, os.path.join(out, "sample.h5"), out, [f"sample.seed={seed}"]))
        print()
    replicate_summary(seeds, per_seed)


def mean_and_error(values):
    """Mean and its standard error (sample standard deviation / sqrt(n); 0 for one value)."""
    n = len(values)
    mean = sum(values) / n
    if n < 2:
        return mean, 0.0
    variance = sum((v - mean) ** 2 for v in values) / (n - 1)
    return mean, math.sqrt(variance / n)


def replicate_summary(seeds, per_seed):
    """Mean change of each figure over the samples, with its standard error, against the tolerance."""
    cases, variants = per_seed[0]["cases"], [v for v in per_seed[0]["changes"][per_seed[0]["cases"][0]]
                                             if not v.startswith("perturbed")]
    print(f"## Over {len(seeds)} samples (seeds {', '.join(str(s) for s in seeds)}): mean change +- standard error\n")
    print("| R_tb | sigma3 | change | peak q | residual q | max dilation | mean within tolerance |")
    print("|---|---|---|---|---|---|---|")
    all_ok = True
    for case in cases:
        rtb, s3 = case
        for variant in variants:
            figures = [mean_and_error([study["changes"][case][variant][q] for study in per_seed]) for q in range(3)]
            ok = (abs(figures[0][0]) < TOLERANCE_Q and abs(figures[1][0]) < TOLERANCE_Q
                  and abs(figures[2][0]) < TOLERANCE_DILATION)
            all_ok &= ok
            (mp, ep), (mr, er), (md, ed) = figures
            print(f"| {rtb} kN | {s3} kPa | {variant.replace('_', ' ')} | {100 * mp:+.2f} +- {100 * ep:.2f} % | "
                  f"{100 * mr:+.2f} +- {100 * er:.2f} % | {100 * md:+.3f} +- {100 * ed:.3f} % | "
                  f"{'yes' if ok else 'NO'} |")
    print(f"\nall mean changes within tolerance: {'yes' if all_ok else 'NO'}")


def study(args, root, sample, out_dir, prepare_sets=()):
    """The study on one sample (prepared first if missing); prints its tables, returns its changes."""
    os.makedirs(out_dir, exist_ok=True)
    if not os.path.exists(sample):
        print(f"preparing {sample} ...", file=sys.stderr)
        # The free-disc sample (e ~ 0.257) the study in docs/dem.md was made on.
        cmd = [args.bondlab, "prepare", "--config", os.path.join(root, "data", "dem", "paper.toml"),
               "--set", "preparation.fixed_rotation=0", "--set", "preparation.void_ratio_tolerance=0",
               "--out", sample]
        for s in prepare_sets:
            cmd += ["--set", s]
        code = run(cmd, os.path.join(out_dir, "prepare.log"))
        if code != 0:
            sys.exit(f"bondlab prepare exited with {code}")

    cases = [c for c in CASES if c in args.cases]  # the changes run and tabled
    results = {}

    def run_all(jobs):
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            futures = {pool.submit(biaxial, args.bondlab, sample, out_dir, name, s3, rtb, sets): name
                       for name, s3, rtb, sets in jobs}
            for future in concurrent.futures.as_completed(futures):
                results[futures[future]] = future.result()
                print(f"done: {futures[future]}", file=sys.stderr)

    # The default protocol first; the halved rate and damping are read back from its record.
    defaults = [(f"rtb{rtb}_s{s3}_default", s3, rtb, args.set) for rtb, s3 in CASES]
    defaults.append(("rtb0_s100_default", 100, 0, args.set))
    run_all(defaults)
    reference = results["rtb0_s50_default"]
    inertial, damping = reference["inertial_number_nominal"], reference["local_damping"]
    contact = reference.get("contact_damping", 0.0)  # absent from summaries of older versions
    safety = reference["time_step_s"] / reference["critical_time_step_s"]
    # Halving the time step changes no physics, only the trajectory of a chaotic system: its change
    # measures how far two runs of the same test scatter, the floor under any convergence check.
    variants = {
        "half_rate": [f"biaxial.inertial_number={inertial / 2}"],
        # A quarter of the rate: whether a change under half the rate continues (a trend) or not
        # (the scatter between samples). Not run by default.
        "quarter_rate": [f"biaxial.inertial_number={inertial / 4}"],
        # All the numerical damping: the contact dashpots too where the protocol has them.
        "half_damping": [f"dem.local_damping={damping / 2}"]
        + ([f"dem.contact_damping={contact / 2}"] if contact > 0 else []),
        "half_time_step": [f"dem.time_step_safety={safety / 2}"],
        # A time step longer by one part in a million: the same physics to six digits, another
        # trajectory. Not run by default; its change is the scatter of the test itself.
        "perturbed": [f"dem.time_step_safety={safety * (1.0 + 1e-6)!r}"],
        "perturbed_minus": [f"dem.time_step_safety={safety * (1.0 - 1e-6)!r}"],
    }
    chosen = [v for v in args.variants.split(",") if v]
    unknown = [v for v in chosen if v not in variants]
    if unknown:
        sys.exit(f"--variants: unknown {', '.join(unknown)} (expected some of {', '.join(variants)})")
    variants = {v: variants[v] for v in chosen}
    # The variant's own setting comes last, so that it wins over the same key given with --set.
    halved = [(f"rtb{rtb}_s{s3}_{v}", s3, rtb, args.set + sets) for rtb, s3 in cases for v, sets in variants.items()]
    run_all(halved)
    print(f"default protocol: inertial number {inertial:g}, local damping {damping:g} "
          f"(on the velocity about the walls' affine field: {reference['damp_fluctuation']})\n")
    jobs = sorted(defaults + halved, key=lambda j: (j[2], j[1], j[0]))
    print("| R_tb | sigma3 | run | peak q [kPa] | distinct | eps_a at peak | residual q [kPa] | max dilation | "
          "final eps_v | I measured | UFR | sigma3 err max | wall [s] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, s3, rtb, _ in jobs:
        r = results[name]
        print(f"| {rtb} kN | {s3} kPa | {name.split('_', 2)[2]} | {r['peak_q_Pa'] / 1e3:.2f} | "
              f"{'yes' if r['peak_is_distinct'] else 'no'} | {100 * r['axial_strain_at_peak']:.2f} % | "
              f"{r['residual_q_Pa'] / 1e3:.2f} | {100 * r['max_dilation']:.3f} % | "
              f"{100 * r['final_volumetric_strain']:.3f} % | {r['inertial_number_measured_median']:.2e} | "
              f"{r['unbalanced_force_ratio_median']:.1e} | {100 * r['sigma3_error_max']:.2f} % | "
              f"{r['wall_seconds_this_process']:.0f} |")
    print()
    def changes(rtb, s3, variant):
        base, r = results[f"rtb{rtb}_s{s3}_default"], results[f"rtb{rtb}_s{s3}_{variant}"]
        return (r["peak_q_Pa"] / base["peak_q_Pa"] - 1.0, r["residual_q_Pa"] / base["residual_q_Pa"] - 1.0,
                r["max_dilation"] - base["max_dilation"])

    # With the perturbed runs, the scatter of each figure of each test: the largest change that a
    # perturbation of no physical meaning gives it. A change that exceeds both the tolerance and
    # this scatter is one the test resolves.
    scatter_runs = [v for v in ("perturbed", "perturbed_minus") if v in variants]
    print("| R_tb | sigma3 | change | peak q | residual q | max dilation | within tolerance |"
          + (" beyond the scatter |" if scatter_runs else ""))
    print("|---|---|---|---|---|---|---|" + ("---|" if scatter_runs else ""))
    all_ok = True
    scatter = {case: [max(abs(changes(*case, v)[q]) for v in scatter_runs) for q in range(3)]
               for case in cases} if scatter_runs else {}
    for rtb, s3 in cases:
        for variant in variants:
            dp, dr, dd = changes(rtb, s3, variant)
            ok = abs(dp) < TOLERANCE_Q and abs(dr) < TOLERANCE_Q and abs(dd) < TOLERANCE_DILATION
            if variant not in scatter_runs:
                all_ok &= ok  # the perturbations change no protocol
            line = (f"| {rtb} kN | {s3} kPa | {variant.replace('_', ' ')} | {100 * dp:+.2f} % | {100 * dr:+.2f} % | "
                    f"{100 * dd:+.3f} % | {'yes' if ok else 'NO'} |")
            if scatter_runs:
                if variant in scatter_runs:
                    line += " (scatter) |"
                else:
                    names = ("peak", "residual", "dilation")
                    limits = (TOLERANCE_Q, TOLERANCE_Q, TOLERANCE_DILATION)
                    beyond = [names[q] for q, d in enumerate((dp, dr, dd)) if abs(d) > max(limits[q], scatter[(rtb, s3)][q])]
                    line += f" {', '.join(beyond) if beyond else 'none'} |"
            print(line)
    print()
    if scatter_runs:
        print("scatter of each test (largest change under a time step perturbed by 1e-6): ")
        for rtb, s3 in cases:
            sp, sr, sd = scatter[(rtb, s3)]
            print(f"  R_tb {rtb} kN, sigma3 {s3} kPa: peak {100 * sp:.2f} %, residual {100 * sr:.2f} %, "
                  f"max dilation {100 * sd:.3f} % strain")
        print()
    for label, key in (("peak", "peak_q_Pa"), ("residual", "residual_q_Pa")):
        points = []
        for s3 in (50, 100, 200):
            q = results[f"rtb0_s{s3}_default"][key]
            points.append((s3 * 1e3 + q, q))  # s = p = sigma3 + q, t = q
        c, phi = fit_envelope(points)
        print(f"unbonded {label} envelope over sigma3 = 50/100/200 kPa: c = {c / 1e3:.2f} kPa, phi = {phi:.2f} deg")
    print(f"\nall changes within tolerance: {'yes' if all_ok else 'NO'}")
    return {"cases": cases, "changes": {case: {v: changes(*case, v) for v in variants} for case in cases}}


if __name__ == "__main__":
    main()
