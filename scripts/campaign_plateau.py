#!/usr/bin/env python3
"""The plateau of a campaign's curves (docs/dem.md, "The paper's findings on replicate specimens").

For each (R_tb, sigma3) of a finished campaign: the mean q over a late window against the mean q
over a middle window, per run, then mean +- sd over the replicates (1: the plateau holds, below 1:
it softens), and the fluctuation of q about the plateau (sd of q over both windows / its mean). A
curve that rises to a fluctuating plateau has a highest point above its end however flat the
plateau is; these two numbers tell the two apart.

    scripts/campaign_plateau.py CAMPAIGN_DIR [--middle 0.05 0.10] [--late 0.13 0.15]
"""
import argparse
import csv
import os
import statistics
import sys


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("campaign", help="a campaign's output directory (campaign.csv, runs/)")
    parser.add_argument("--middle", nargs=2, type=float, default=(0.05, 0.10), metavar=("FROM", "TO"))
    parser.add_argument("--late", nargs=2, type=float, default=(0.13, 0.15), metavar=("FROM", "TO"))
    args = parser.parse_args()
    table = os.path.join(args.campaign, "campaign.csv")
    if not os.path.isfile(table):
        sys.exit(f"{table}: no campaign.csv (is this a finished campaign's directory?)")
    cells = {}
    for run in csv.DictReader(open(table)):
        if run["status"] != "done":
            continue
        rows = list(csv.DictReader(open(os.path.join(args.campaign, "runs", run["name"], "series.csv"))))
        q = [(float(r["axial_strain"]), float(r["q_Pa"])) for r in rows]
        middle = [v for e, v in q if args.middle[0] <= e <= args.middle[1]]
        late = [v for e, v in q if args.late[0] <= e <= args.late[1]]
        if not middle or not late:
            sys.exit(f"{run['name']}: no records in the windows (the curve ends at {q[-1][0]:.3g})")
        both = [v for e, v in q if args.middle[0] <= e <= args.late[1]]
        key = (float(run.get("rtb_N", "nan")), float(run.get("sigma3_Pa", "nan")))
        cells.setdefault(key, []).append((statistics.fmean(late) / statistics.fmean(middle),
                                          statistics.pstdev(both) / statistics.fmean(both)))

    def mean_sd(values):
        return statistics.fmean(values), (statistics.stdev(values) if len(values) > 1 else float("nan"))

    print(f"late q ({args.late[0]:.3g}-{args.late[1]:.3g}) / middle q ({args.middle[0]:.3g}-{args.middle[1]:.3g}) "
          "and the fluctuation of q, mean ± sd over the replicates:")
    print(f"{'R_tb [N]':>9} {'sigma3 [kPa]':>13} {'n':>3} {'late/middle':>16} {'sd(q)/mean(q)':>16}")
    for (rtb, s3), values in sorted(cells.items()):
        ratio, fluctuation = mean_sd([v[0] for v in values]), mean_sd([v[1] for v in values])
        print(f"{rtb:>9g} {s3 / 1e3:>13g} {len(values):>3} {ratio[0]:>9.3f} ± {ratio[1]:<5.3f}"
              f" {fluctuation[0]:>9.3f} ± {fluctuation[1]:<5.3f}")


if __name__ == "__main__":
    main()
