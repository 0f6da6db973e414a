#!/usr/bin/env python3
"""Compares benchmark result files (the --json of every benchmark in this folder) of two variants.

  benchmarks/compare.py A.json B.json               every number that differs, and by how much
  benchmarks/compare.py A1.json A2.json --against B1.json B2.json
                                                    paired runs (seeds, or alternating timing
                                                    runs on one machine): per number, the mean of
                                                    each side, the mean paired difference B - A
                                                    and its standard error, flagged where it is
                                                    more than twice that
  --ignore KEY ...   leave out numbers under keys that contain KEY (e.g. --ignore _s time for the
                     timings when checking that a refactoring changed no result)
  --all              list the numbers that agree too

Exits 0 when every compared number is identical on both sides, 1 otherwise, 2 for bad input: so
`compare.py before.json after.json --ignore _s` is the check that a change kept every result.
Numbers are the JSON's leaves, named by their path ("default.ours.detection_rate",
"frames[3].error_deg"); a leaf on one side only is reported as missing. Written in Python's
standard library, as the benchmarks' JSON needs no more.
"""
import argparse
import json
import math
import sys


def leaves(value, path=""):
    """The numeric leaves of a JSON value as {path: number}."""
    found = {}
    if isinstance(value, dict):
        for key, item in value.items():
            found.update(leaves(item, f"{path}.{key}" if path else str(key)))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            found.update(leaves(item, f"{path}[{index}]"))
    elif isinstance(value, (int, float)):  # bools too, as 0 and 1
        found[path] = float(value)
    return found


def read(paths):
    runs = []
    for path in paths:
        try:
            with open(path) as file:
                runs.append(leaves(json.load(file)))
        except (OSError, ValueError) as error:
            sys.exit(f"compare: {path}: {error}")
    return runs


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("files", nargs="+", help="A.json B.json, or the A files with --against the B files")
    parser.add_argument("--against", nargs="+", default=None, help="the B files of paired runs, in the A files' order")
    parser.add_argument("--ignore", nargs="*", default=[], help="leave out keys containing any of these")
    parser.add_argument("--all", action="store_true", help="list the numbers that agree too")
    args = parser.parse_args(argv)
    if args.against is not None:
        a_files, b_files = args.files, args.against
    elif len(args.files) == 2:
        a_files, b_files = args.files[:1], args.files[1:]
    else:
        parser.error("give A.json B.json, or the A files and --against the B files")
    if not a_files or len(a_files) != len(b_files):
        parser.error(f"paired runs need as many B files as A files ({len(a_files)} and {len(b_files)})")
    a_runs, b_runs = read(a_files), read(b_files)

    keys = sorted(set().union(*a_runs, *b_runs))
    keys = [key for key in keys if not any(part in key for part in args.ignore)]
    differing = 0
    paired = len(a_runs) > 1
    print(f"{'number':<60} {'A':>12} {'B':>12} {'B - A':>12}" + (f" {'s.e.':>10}" if paired else ""))
    for key in keys:
        if any(key not in run for run in a_runs + b_runs):
            differing += 1
            print(f"{key:<60} missing on one side")
            continue
        a = [run[key] for run in a_runs]
        b = [run[key] for run in b_runs]
        differences = [y - x for x, y in zip(a, b)]
        same = all(d == 0 for d in differences)
        differing += not same
        if same and not args.all:
            continue
        mean_a, mean_b = sum(a) / len(a), sum(b) / len(b)
        mean_d = sum(differences) / len(differences)
        line = f"{key:<60} {mean_a:>12.6g} {mean_b:>12.6g} {mean_d:>+12.4g}"
        if paired:
            variance = sum((d - mean_d) ** 2 for d in differences) / (len(differences) - 1)
            error = math.sqrt(variance / len(differences))
            flag = "  *" if abs(mean_d) > 2 * error else ""
            line += f" {error:>10.3g}{flag}"
        print(line)
    print(f"compare: {len(keys)} numbers, {differing} differ" +
          (f" ({len(a_runs)} paired runs; * more than twice its standard error)" if paired else ""))
    return 0 if differing == 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
