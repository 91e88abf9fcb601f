"""The study harness (taichi_srsph/study.py): resumable rows written atomically, and the function
children that tools measure in (their row, or an error row naming the case)."""
import json
import os
import textwrap

from taichi_srsph.study import ROOT, Rows, row_key, run_function_child

CHILD = textwrap.dedent("""
    import argparse, sys, time
    import taichi_srsph
    from taichi_srsph.study import child_args, emit

    ap = argparse.ArgumentParser()
    ap.add_argument("--child")
    what, = child_args(ap.parse_args().child)
    if what == "fail":
        sys.exit("failed on purpose")
    if what == "sleep":
        time.sleep(30)
    emit({"what": what, "package": taichi_srsph.__file__})
""")


def test_rows_resume_in_order_and_round_trip(tmp_path):
    path = tmp_path / "sub" / "rows.json"
    rows = Rows.load(path, indent=1)
    assert len(rows) == 0 and not path.exists()
    rows.put({"key": "b", "v": 1})
    rows.put({"key": "a", "v": 2})
    rows.put({"key": "b", "v": 3})  # replaces in place
    again = Rows.load(path, indent=1)
    assert again.keys() == ["b", "a"] and again.get("b")["v"] == 3 and "a" in again
    assert path.read_text() == json.dumps([{"key": "b", "v": 3}, {"key": "a", "v": 2}], indent=1)
    assert os.listdir(path.parent) == ["rows.json"]  # no temporary file left behind


def test_rows_under_a_field_keep_the_rest_of_the_document(tmp_path):
    path = tmp_path / "study.json"
    rows = Rows(path, field="rows", summary=True, document=lambda rs: {"scene": "sod", "rows": rs, "n": len(rs)})
    rows.put({"key": "x", "status": "completed", "err": float("nan")})
    rows.put({"key": "y", "status": "failed"})
    data = json.loads(path.read_text())
    assert data["scene"] == "sod" and data["n"] == 2 and data["rows"][0]["err"] is None
    kept = Rows(path, field="rows").read(keep=lambda r: r["status"] == "completed")
    assert kept.keys() == ["x"]


def test_row_key_sorts_the_overrides():
    assert row_key("sod", {}) == "sod "
    assert row_key("tangential", {"vt_r": 0.9, "n_left": 400}) == "tangential n_left=400 vt_r=0.9"


def test_function_child_returns_its_row_or_an_error_row(tmp_path):
    script = tmp_path / "tool.py"
    script.write_text(CHILD)
    row = run_function_child(script, ["ok"], 60, case=1)
    # the child imports the parent's checkout, wherever the script lies
    assert row["what"] == "ok" and row["package"] == str(ROOT / "taichi_srsph" / "__init__.py")
    row = run_function_child(script, ["fail"], 60, case=2, args=["fail"])
    assert row["case"] == 2 and row["args"] == ["fail"] and "failed on purpose" in row["error"]
    row = run_function_child(script, ["sleep"], 1, case=3)
    assert row == {"case": 3, "error": "timed out after 1 s"}
