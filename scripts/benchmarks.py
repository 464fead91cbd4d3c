#!/usr/bin/env python3
"""Appends dated rows to BENCHMARKS.md (Python 3 standard library only).

  python3 scripts/benchmarks.py bench [BENCH ARGS...]
      runs `target/release/railvib bench --json BENCH ARGS...` and adds the machine's
      measured limits and, per backend and size, element-steps/s and the fractions of the
      FMA peak and the triad bandwidth (with --scenario or --preset: the scenario's model,
      and its run's time at that rate);
  python3 scripts/benchmarks.py run RUN_DIR [--command CMD] [--commit HASH]
      adds the wall time of each stage of a finished run (its summary.md) and the whole
      run (its manifest.json), e.g. of `cargo run --release` on the default scenario.

A row: date | commit | machine | command | figure | value | unit. The commit is the
checkout's HEAD (with "+" when the tree has changes) unless --commit names the build that
made the run. The machines are shared and noisy: compare rows of one session, as ratios.
"""

import datetime
import json
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TABLE = os.path.join(ROOT, "BENCHMARKS.md")
HEADER = "| date | commit | machine | command | figure | value | unit |\n| --- | --- | --- | --- | --- | --- | --- |\n"


def commit():
    head = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True, check=True).stdout.strip()
    # The table itself is not the build.
    dirty = subprocess.run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no",
                            "--", ".", ":!BENCHMARKS.md"],
                           capture_output=True, text=True, check=True).stdout.strip()
    return head + ("+" if dirty else "")


def machine():
    model = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} threads"


def append(rows, command, rev):
    """Writes `rows` ((figure, value, unit), ...) under the table's header."""
    if not os.path.exists(TABLE):
        sys.exit(f"{TABLE} is missing (its header explains the table)")
    date = datetime.date.today().isoformat()
    where = machine()
    with open(TABLE, "a") as f:
        for figure, value, unit in rows:
            f.write(f"| {date} | {rev} | {where} | `{command}` | {figure} | {value} | {unit} |\n")
    print(f"{len(rows)} rows added to {TABLE}")


def bench(args):
    exe = os.path.join(ROOT, "target", "release", "railvib")
    cmd = [exe, "bench", "--json", *args]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    report = json.loads(out)
    m = report["machine"]
    rows = [
        (f"f32 FMA peak, {m['threads']} threads ({m['isa']})", f"{m['fma_flops'] / 1e9:.1f}", "GFLOP/s"),
        (f"f32 FMA peak, 1 thread ({m['isa']})", f"{m['fma_flops_one_thread'] / 1e9:.1f}", "GFLOP/s"),
        (f"triad bandwidth, {m['threads']} threads", f"{m['bandwidth'] / 1e9:.1f}", "GB/s"),
        (f"triad bandwidth, 1 thread", f"{m['bandwidth_one_thread'] / 1e9:.1f}", "GB/s"),
    ]
    scenario = report.get("scenario")
    for r in report["rows"]:
        what = f"{r['family']} soil step, {r['elements']} elements, {r['backend']} {r['device']}"
        if scenario:
            what = f"scenario {scenario['scenario']}: {what}"
        if r["software"]:
            what += " (software)"
        rows.append((what, f"{r['element_steps_per_second'] / 1e6:.3g}", "M element-steps/s"))
        if "run_seconds" in r:
            rows.append((what + f": its run's {scenario['run_steps']} steps x {scenario['runs']}",
                         f"{r['run_seconds']:.3g}", "s"))
        if r["family"] != "hex8":
            rows.append((what, f"{r['point_steps_per_second'] / 1e6:.3g}", "M GLL point-steps/s"))
        lim = r.get("limits")
        if lim:
            rows.append((what + ": of the FMA peak", f"{100 * lim['fraction_of_fma_peak']:.1f}", "%"))
            rows.append((what + ": of the triad bandwidth", f"{100 * lim['fraction_of_bandwidth']:.1f}", "%"))
    append(rows, "railvib bench " + " ".join(args), commit())


def run(args):
    if not args:
        sys.exit("usage: benchmarks.py run RUN_DIR [--command CMD] [--commit HASH]")
    folder, command, rev = args[0], "cargo run --release", None
    rest = args[1:]
    while rest:
        key, value, rest = rest[0], rest[1] if len(rest) > 1 else None, rest[2:]
        if value is None or key not in ("--command", "--commit"):
            sys.exit(f"unknown or incomplete option {key}")
        if key == "--command":
            command = value
        else:
            rev = value
    with open(os.path.join(folder, "manifest.json")) as f:
        manifest = json.load(f)
    if manifest.get("status") != "complete":
        sys.exit(f"{folder}: the run is {manifest.get('status')}, not complete")
    rows = [("whole run, wall", f"{manifest['finished_s'] - manifest['started_s']}", "s")]
    with open(os.path.join(folder, "summary.md")) as f:
        summary = f.read()
    table = re.search(r"\| stage \| wall time \[s\] \|\n\| --- \| --- \|\n((?:\|.*\|\n)+)", summary)
    if table:
        for line in table.group(1).splitlines():
            stage, seconds = [c.strip() for c in line.strip("|").split("|")]
            rows.append((f"stage {stage}, wall", seconds, "s"))
    append(rows, command, rev or commit())


def main():
    if len(sys.argv) < 2 or sys.argv[1] not in ("bench", "run"):
        sys.exit(__doc__)
    {"bench": bench, "run": run}[sys.argv[1]](sys.argv[2:])


if __name__ == "__main__":
    main()
