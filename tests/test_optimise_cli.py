"""``sbhm optimise`` on the command line: the files and the --json object it promises,
exit codes for bad input (2) and infeasible problems (1), a ``kill -9`` and resume that
ends where an uninterrupted run ends, and the Dask path giving the local numbers."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from test_optimise import LOAD, write_problem

ROOT = Path(__file__).resolve().parents[1]


def sbhm(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run([sys.executable, "-m", "sbhm", *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=900)


def test_json_files_and_table(tmp_path):
    path = write_problem(tmp_path, LOAD.replace("generations = 40", "generations = 4"))
    done = sbhm("optimise", str(path), "--out", "out", "--json", "--quiet", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    printed = json.loads(done.stdout)
    out = tmp_path / "out"
    assert printed == json.loads((out / "optimum.json").read_text())
    assert set(printed) == {"best", "evaluations", "method", "history"}
    assert set(printed["best"]) == {"variables", "objective", "constraints", "feasible"}
    assert list(printed["best"]["variables"]) == ["elements.absorber.law.crush_force"]
    assert set(printed["best"]["constraints"]["absorber.max_compression_m <= 0.1"]) == {"value", "satisfied"}
    assert printed["method"] == "differential_evolution"
    assert isinstance(printed["evaluations"], int) and printed["evaluations"] >= 10
    assert [h["generation"] for h in printed["history"]] == list(range(len(printed["history"])))
    frame = pd.read_parquet(out / "evaluations.parquet")
    assert frame["design"].nunique() == printed["evaluations"] + 1  # and the baseline, design -1
    assert {"objective.absorber.max_compression_N", "feasible", "status", "absorber.max_compression_m"} <= set(frame.columns)
    for name in ("convergence.png", "forces.png", "verdicts.json", "manifest.json", "optimise.toml"):
        assert (out / name).is_file(), name
    # the tables: the best design and the verdicts
    table = sbhm("optimise", str(path), "--out", "out", "--quiet", cwd=tmp_path)
    assert table.returncode == 0, table.stderr
    assert "best design (feasible)" in table.stdout and "elements.absorber.law.crush_force" in table.stdout
    assert "0 of " in table.stdout  # resumed: every batch was in the folder already


def test_bad_input_exits_2_and_writes_nothing(tmp_path):
    path = write_problem(tmp_path, LOAD.replace("<= 0.1", "<= lots"))
    done = sbhm("optimise", str(path), "--out", "out", cwd=tmp_path)
    assert done.returncode == 2
    lines = [ln for ln in done.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: study file p.toml line ") and "Traceback" not in done.stderr
    assert not (tmp_path / "out").exists()


def test_infeasible_exits_1_naming_the_constraint(tmp_path):
    path = write_problem(tmp_path, LOAD.replace("high = 20000.0", "high = 5000.0").replace("generations = 40", "generations = 3"))
    done = sbhm("optimise", str(path), "--out", "out", "--json", "--quiet", cwd=tmp_path)
    assert done.returncode == 1
    best = json.loads(done.stdout)["best"]
    value = best["constraints"]["absorber.max_compression_m <= 0.1"]["value"]
    assert not best["feasible"]
    assert "error: no feasible design" in done.stderr
    assert f"absorber.max_compression_m <= 0.1 could not be met: absorber.max_compression_m reaches {value:.4g} m, " \
           f"{value - 0.1:.4g} m above the bound" in done.stderr


def test_kill_9_and_resume_ends_where_an_uninterrupted_run_ends(tmp_path):
    text = LOAD.replace("tol = 1e-5", "tol = 0.0").replace("generations = 40", "generations = 30")
    path = write_problem(tmp_path, text)
    whole = sbhm("optimise", str(path), "--out", "whole", "--json", "--quiet", cwd=tmp_path)
    assert whole.returncode == 0, whole.stderr
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.Popen([sys.executable, "-m", "sbhm", "optimise", str(path), "--out", "part", "--quiet"], cwd=tmp_path,
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    batches = tmp_path / "part" / "generations"
    deadline = time.time() + 600
    while time.time() < deadline and len(list(batches.glob("gen-*.parquet"))) < 5:
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    stored = len(list(batches.glob("gen-*.parquet")))
    assert 5 <= stored < 31, stored  # killed part-way
    assert not (tmp_path / "part" / "optimum.json").exists()
    resumed = sbhm("optimise", str(path), "--out", "part", "--json", "--quiet", cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr
    assert json.loads(resumed.stdout) == json.loads(whole.stdout)
    a = pd.read_parquet(tmp_path / "whole" / "evaluations.parquet")
    b = pd.read_parquet(tmp_path / "part" / "evaluations.parquet")
    pd.testing.assert_frame_equal(a, b)


def test_dask_local_cluster_gives_the_local_numbers(tmp_path):
    pytest.importorskip("distributed")
    path = write_problem(tmp_path, LOAD.replace("generations = 40", "generations = 3"))
    local = sbhm("optimise", str(path), "--out", "local", "--json", "--quiet", cwd=tmp_path)
    dask = sbhm("optimise", str(path), "--out", "dask", "--json", "--quiet", "--scheduler", "dask", "--workers", "2", cwd=tmp_path)
    assert local.returncode == 0 and dask.returncode == 0, dask.stderr
    assert json.loads(local.stdout) == json.loads(dask.stdout)
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "local" / "evaluations.parquet"),
                                  pd.read_parquet(tmp_path / "dask" / "evaluations.parquet"))
