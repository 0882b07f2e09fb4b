"""The user-facing scripts never die silently: a failing step says which step, its exit status, where, and the
log to read; no pipeline can kill its own writer with SIGPIPE; the demo's first stage survives many runs."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = sorted(
    p
    for p in [*(ROOT / "scripts").glob("*.sh"), *(ROOT / "bench").iterdir()]
    if p.is_file() and p.name != "env.sh" and p.read_text().startswith("#!/usr/bin/env bash")
)
# A reader that may stop before its writer ends: under pipefail the writer's SIGPIPE fails the pipeline.
EARLY_READER = re.compile(r"\|\s*(head\b|tail\s+-n\s*\+|grep\s+(-\w*[qm]\w*)|sed\s+-n\s+'?\d+q|awk\b.*\bexit\b)")


def code_lines(path: Path):
    for number, line in enumerate(path.read_text().splitlines(), 1):
        if not line.lstrip().startswith("#"):
            yield number, line


def test_there_are_scripts_to_check():
    names = {p.name for p in SCRIPTS}
    assert {"setup.sh", "test.sh", "demo.sh", "record.sh", "run.sh", "sim"} <= names


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_no_pipeline_stops_reading_early(script: Path):
    offending = [f"{script.name}:{n}: {line.strip()}" for n, line in code_lines(script) if EARLY_READER.search(line)]
    assert offending == []


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_script_reports_a_failing_step(script: Path):
    text = script.read_text()
    assert re.search(r"^source .*env\.sh\"?$", text, re.M), "does not source scripts/env.sh (its error report)"
    if script.name == "test.sh":  # runs every suite to the end and collects their exit statuses itself
        assert "set -uo pipefail" in text
    else:
        assert re.search(r"^set -euo pipefail$", text, re.M)


def test_a_failing_step_says_its_name_status_place_and_log(tmp_path: Path):
    script = tmp_path / "job.sh"
    script.write_text(f"""set -euo pipefail
source {ROOT}/scripts/env.sh
drumsim_step "making the thing" /var/log/thing.log
inner() {{ return 3; }}
inner
echo never
""")
    done = subprocess.run(["bash", str(script)], capture_output=True, text=True, timeout=30)
    assert done.returncode == 3
    assert "never" not in done.stdout
    errors = [line for line in done.stderr.splitlines() if "error:" in line]
    assert len(errors) == 1, done.stderr  # one report, not one per function level
    assert re.search(r"making the thing failed with exit status 3 at .*job\.sh:[45]: return 3", errors[0])
    assert "its log: /var/log/thing.log" in done.stderr


def test_a_failure_inside_a_process_substitution_is_not_reported_as_the_scripts(tmp_path: Path):
    script = tmp_path / "job.sh"
    script.write_text(f"set -euo pipefail\nsource {ROOT}/scripts/env.sh\nmapfile -t x < <(false)\necho done\n")
    done = subprocess.run(["bash", str(script)], capture_output=True, text=True, timeout=30)
    assert done.returncode == 0 and done.stdout == "done\n"
    assert "error" not in done.stderr


def test_the_demo_refuses_an_unknown_stage():
    done = subprocess.run(
        ["bash", "scripts/demo.sh", "--only", "dance"], cwd=ROOT, capture_output=True, text=True, timeout=60
    )
    assert done.returncode != 0
    assert "unknown stage 'dance'" in done.stderr


def run_kit_stage(out: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "DEMO_OUT": str(out)}
    return subprocess.run(
        ["bash", "scripts/demo.sh", "--only", "kit"], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300
    )


def test_the_demos_first_stage_survives_many_runs_side_by_side(tmp_path: Path):
    # Stage 1 once died in 38 of 100 runs on a busy machine (check_urdf | head under pipefail). Three runs at a
    # time on two cores keep the machine busy while each runs.
    runs = 12
    with ThreadPoolExecutor(max_workers=3) as pool:
        results = list(pool.map(run_kit_stage, [tmp_path / f"run{i}" for i in range(runs)]))
    failed = [(i, r.returncode, r.stderr[-400:]) for i, r in enumerate(results) if r.returncode != 0]
    assert failed == []
    for i, r in enumerate(results):
        assert "robot name is: drummer" in r.stdout.lower() or "robot name is:" in r.stdout, r.stdout[:400]
        assert (tmp_path / f"run{i}" / "kit_report.txt").stat().st_size > 0


def test_the_summary_counts_a_skip_as_a_failure_after_a_full_build(tmp_path: Path) -> None:
    (tmp_path / "pytest.xml").write_text(
        '<testsuites><testsuite name="s"><testcase classname="a" name="ok"/>'
        '<testcase classname="a" name="needs_nodes"><skipped message="not built"/></testcase></testsuite></testsuites>'
    )
    summary = [sys.executable, str(ROOT / "scripts" / "test_summary.py"), str(tmp_path)]
    lenient = subprocess.run(summary, capture_output=True, text=True)
    strict = subprocess.run(summary + ["--no-skips"], capture_output=True, text=True)
    assert lenient.returncode == 0 and "1 passed, 0 failed, 1 skipped" in lenient.stdout
    assert strict.returncode == 1 and "SKIPPED (after a full build, a failure)" in strict.stdout
    assert f"{tmp_path.name}/pytest.xml: a.needs_nodes" in strict.stdout


def workspace_env(tmp_path: Path, how: str) -> dict[str, str]:
    """The environment a script has after sourcing the workspace `how` (a bash line), in a clean environment whose
    TMPDIR (one of the variables setup.bash reads) is new to the cache."""
    env = {"HOME": os.environ.get("HOME", "/root"), "PATH": "/usr/bin:/bin", "TMPDIR": str(tmp_path)}
    script = f"set -euo pipefail\nsource {ROOT}/scripts/env.sh\n{how}\nenv -0\n"
    done = subprocess.run(["bash", "-c", script], env=env, capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    return dict(item.split("=", 1) for item in done.stdout.split("\0") if item and not item.startswith("_="))


def test_the_cached_workspace_environment_is_the_one_setup_bash_makes(tmp_path: Path):
    direct = workspace_env(tmp_path, f"set +u; source {ROOT}/devel/setup.bash; set -u")
    before = set((ROOT / "build" / "workspace_env").glob("*.sh"))
    first = workspace_env(tmp_path, "drumsim_source_workspace")  # sources setup.bash, keeps its exports
    written = set((ROOT / "build" / "workspace_env").glob("*.sh")) - before
    assert len(written) == 1
    cached = workspace_env(tmp_path, "drumsim_source_workspace")  # replays them
    assert first == direct and cached == direct
    assert "ROS_PACKAGE_PATH" in cached and str(ROOT / "devel") in cached["CMAKE_PREFIX_PATH"]
