"""benchmarks/compare.py on small result files (pytest)."""
import json
import os
import subprocess
import sys

COMPARE = os.path.join(os.path.dirname(__file__), "compare.py")


def run(tmp_path, *sides, options=()):
    paths = []
    for index, side in enumerate(sides):
        if side == "--against":
            paths.append("--against")
            continue
        path = tmp_path / f"{index}.json"
        path.write_text(json.dumps(side))
        paths.append(str(path))
    return subprocess.run([sys.executable, COMPARE, *paths, *options], capture_output=True, text=True)


def test_identical_results_exit_zero_even_when_the_timings_differ(tmp_path):
    a = {"default": {"ours": {"detection_rate": 0.95, "time_s": 3.1}}, "seeds": 5}
    b = {"default": {"ours": {"detection_rate": 0.95, "time_s": 2.7}}, "seeds": 5}
    assert run(tmp_path, a, b).returncode == 1
    result = run(tmp_path, a, b, options=["--ignore", "_s"])
    assert result.returncode == 0, result.stdout
    assert "2 numbers, 0 differ" in result.stdout


def test_names_each_number_that_differs_by_its_path(tmp_path):
    a = {"rows": [{"error_deg": 0.5}, {"error_deg": 0.25}], "flag": True}
    b = {"rows": [{"error_deg": 0.5}, {"error_deg": 0.375}], "flag": True, "extra": 1}
    result = run(tmp_path, a, b)
    assert result.returncode == 1
    assert "rows[1].error_deg" in result.stdout and "+0.125" in result.stdout
    assert "extra" in result.stdout and "missing on one side" in result.stdout
    assert "rows[0].error_deg" not in result.stdout  # equal, and --all not given


def test_paired_runs_give_the_mean_difference_and_its_standard_error(tmp_path):
    a = [{"t": 10.0}, {"t": 12.0}, {"t": 11.0}]
    b = [{"t": 9.0}, {"t": 11.0}, {"t": 9.5}]  # differences -1, -1, -1.5: mean -1.1667, s.e. 0.1667
    result = run(tmp_path, *a, "--against", *b)
    assert result.returncode == 1
    line = next(line for line in result.stdout.splitlines() if line.startswith("t "))
    fields = line.split()
    assert float(fields[1]) == 11.0 and abs(float(fields[2]) - 9.8333) < 1e-3
    assert abs(float(fields[3]) + 1.1667) < 1e-3 and abs(float(fields[4]) - 0.1667) < 1e-3
    assert fields[5] == "*"
    assert run(tmp_path, *a, "--against", *b[:2]).returncode == 2  # unpaired
