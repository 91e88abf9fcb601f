"""The ``tradeoff`` command: every combination runs, rows carry the error against the exact
solution and the run time, an interrupted or repeated study resumes, bad input is refused."""
import csv
import json


SMALL = ["--set", "n_left=80", "--set", "n_right=10", "--set", "t_end=0.2"]


def test_tradeoff_runs_every_combination_and_resumes(cli, tmp_path):
    out = tmp_path / "study"
    r = cli("tradeoff", "sod", *SMALL, "--vary", "order=1,2", "--out", out, timeout=600)
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(open(out / "tradeoff.csv")))
    assert [row["key"] for row in rows] == ["order=1", "order=2"]
    assert all(row["status"] == "completed" for row in rows)
    err = {row["key"]: float(row["error"]) for row in rows}
    # the second-order scheme must beat the first-order one on the same particles (reason: MUSCL)
    assert err["order=2"] < err["order=1"]
    data = json.load(open(out / "tradeoff.json"))
    assert all(row["run_seconds"] > 0 and row["particle_steps_per_second"] > 0 for row in data["rows"])
    assert "order=2" in data["pareto"]  # the most accurate configuration is always on the front
    assert (out / "tradeoff.png").stat().st_size > 10_000
    # a second call skips what is done (an interrupted study resumes the same way)
    r = cli("tradeoff", "sod", *SMALL, "--vary", "order=2,1", "--out", out)
    assert r.returncode == 0 and "2 already done" in r.stderr, r.stderr
    assert len(list(csv.DictReader(open(out / "tradeoff.csv")))) == 2

def test_tradeoff_bad_input_is_refused(cli, tmp_path):
    for args, word in [(["--vary", "cfl=0.3,7"], "cfl"), (["--vary", "nosuch=1"], "nosuch"),
                       (["--vary", "order=3"], "order"), ([], "--vary"), (["--vary", "cfl"], "key=v1")]:
        out = tmp_path / "x"
        r = cli("tradeoff", "sod", *args, "--out", out)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1 and word in lines[0], (args, r.stderr)
        assert not out.exists()
