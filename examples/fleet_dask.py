#!/usr/bin/env python3
"""Noise terms of a fleet of sensors with Dask: one static log per sensor in a directory (any
format mimu.read_log reads), every gyro axis through mimu.allan on the workers, one CSV row per
sensor and axis with ARW, bias instability and RRW, their intervals and units.

    python examples/fleet_dask.py LOGDIR -o fleet.csv                 # a LocalCluster
    python examples/fleet_dask.py LOGDIR -o fleet.csv --scheduler tcp://host:8786

A log that cannot be read or analysed gives a row with its error instead of stopping the run.
"""
import argparse
import csv
import os
import sys

TERMS = ("arw", "bias_instability", "rrw")
COLUMNS = (["log", "imu", "axis", "samples", "rate_hz", "unit"]
           + [f"{t}{s}" for t in TERMS for s in ("", "_ci_low", "_ci_high", "_unit")]
           + ["error"])


def analyse(path, ci=0.683):
    """The rows of one log: one per IMU and gyro axis (runs on a Dask worker)."""
    import numpy as np

    import mimu

    name = os.path.basename(path)
    try:
        log = mimu.read_log(path)
        if log.rate_hz is None:
            raise ValueError(f"{name}: fewer than two frames")
        rows = []
        for i, imu in enumerate(log.imu_names):
            ok = log.valid[:, i]
            for a, axis in enumerate("xyz"):
                y = np.ascontiguousarray(log.gyro[ok, i, a])
                r = mimu.allan(y, log.rate_hz, data_type="freq", ci=ci, unit=log.gyro_unit)
                row = {"log": name, "imu": imu, "axis": axis, "samples": len(y),
                       "rate_hz": log.rate_hz, "unit": log.gyro_unit, "error": ""}
                for t in TERMS:
                    term = getattr(r.noise, t)
                    row[t] = term.value
                    row[f"{t}_ci_low"] = term.ci_low
                    row[f"{t}_ci_high"] = term.ci_high
                    row[f"{t}_unit"] = term.unit
                rows.append(row)
        return rows
    except (OSError, ValueError) as e:
        return [{"log": name, "error": str(e)}]


def logs_in(directory):
    """Every file (and ROS 2 bag directory) of `directory`, sorted."""
    out = []
    for entry in sorted(os.listdir(directory)):
        p = os.path.join(directory, entry)
        if os.path.isfile(p) and not entry.startswith(".") or os.path.isfile(os.path.join(p, "metadata.yaml")):
            out.append(p)
    return out


def run(directory, output, scheduler=None, workers=2, threads=False, ci=0.683):
    """Analyses every log of `directory` on a Dask cluster and writes the table; returns the rows."""
    from dask.distributed import Client, LocalCluster

    paths = logs_in(directory)
    if not paths:
        raise SystemExit(f"{directory}: no logs")
    cluster = None
    if scheduler:
        client = Client(scheduler)
    else:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=not threads,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        futures = client.map(analyse, paths, ci=ci, pure=False)
        rows = [row for f in futures for row in f.result()]
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    with open(output, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        for row in rows:
            w.writerow({k: ("" if row.get(k) is None else row.get(k, "")) for k in COLUMNS})
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("directory", help="one static log per sensor")
    ap.add_argument("-o", "--output", required=True, help="the table to write (CSV)")
    ap.add_argument("--scheduler", help="address of a Dask scheduler (default: a LocalCluster)")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster workers (default 2)")
    ap.add_argument("--threads", action="store_true", help="LocalCluster of threads, not processes")
    ap.add_argument("--ci", type=float, default=0.683, help="confidence of the intervals")
    a = ap.parse_args(argv)
    rows = run(a.directory, a.output, a.scheduler, a.workers, a.threads, a.ci)
    bad = [r for r in rows if r.get("error")]
    print(f"{a.output}: {len(rows) - len(bad)} channels of {len({r['log'] for r in rows})} logs"
          + (f", {len(bad)} logs failed" if bad else ""))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
