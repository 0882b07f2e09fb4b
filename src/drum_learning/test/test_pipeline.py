"""The recording pipeline end to end: real ROS masters, real nodes and nodelets, real rosbag record (no mocks).

record.sh (the nodelets of trial_pipeline) on a short tab gives a bag that check_bag passes; a malformed and an
infeasible tab fail with their message and leave no bag and no process; a 4-trial dataset with -j2 is complete and
deterministic; a killed worker's trial is redone; check_bag fails on a bag with a removed audio chunk and on a
truncated bag; replaying a bag's /drum/hits into a fresh drum_synth reproduces its audio exactly; record.launch (the
stand-alone nodes and rosbag record) gives a bag that check_bag passes, with the same payloads as record.sh's; a
worker's master logs to its file alone, loading neither rospy nor numpy.
"""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import rosbag
from rosgraph_msgs.msg import Clock

from drum_learning import check_bag
from drum_learning.evaluation.tabs import missing_nodes
from drum_learning.io.bagreader import read_bag

MISSING = missing_nodes()
pytestmark = pytest.mark.skipif(bool(MISSING), reason="needs the nodes, not built yet: " + ", ".join(MISSING))

ROOT = Path(__file__).resolve().parents[3]
FIXTURES = Path(__file__).resolve().parent / "fixtures"


def run(*argv: str, timeout: float = 180, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """The command in a session of its own: on a timeout its whole process group goes, not only its shell
    (a roscore or node left over would fail every later test's "no process left behind"). env: variables added
    to this process's environment."""
    proc = subprocess.Popen(
        list(argv),
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        env={**os.environ, **(env or {})},
    )
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            out, err = proc.communicate(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            out, err = proc.communicate()
        pytest.fail(f"{' '.join(argv)} did not finish within {timeout:.0f} s:\n{out}\n{err}")
    return subprocess.CompletedProcess(list(argv), proc.returncode, out, err)


ROS_PROGRAMS = {
    "rosmaster", "roscore", "drum_sim", "drum_synth", "drum_planner", "trial_recorder", "trial_pipeline", "record"
}  # fmt: skip


def ros_processes() -> list[str]:
    """ "PID ARGS" of this workspace's ROS programs (started from it, or run from it): the program (argv[0], or the
    script that a python interpreter runs) by name, so that a compiler building drum_planner.cpp beside the test is
    not one, nor a node of another checkout or of another root (a chroot shares the process table)."""
    ours, root = os.readlink("/proc/self/root"), str(ROOT)
    found = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            argv = (proc / "cmdline").read_bytes().split(b"\0")
            if os.readlink(proc / "root") != ours:
                continue
            cwd = os.readlink(proc / "cwd")
        except OSError:  # gone meanwhile, or not ours to read
            continue
        args = [a.decode(errors="replace") for a in argv if a]
        programs = [Path(a).name for a in args[:2] if not a.startswith("-")]
        if programs and Path(args[0]).name.startswith("python"):
            programs = programs[1:]
        elif programs:
            programs = programs[:1]
        if set(programs) & ROS_PROGRAMS and (cwd.startswith(root) or any(root in a for a in args)):
            found.append(f"{proc.name} {' '.join(args)}")
    return found


@pytest.fixture(scope="module")
def recorded(tmp_path_factory) -> Path:
    bag = tmp_path_factory.mktemp("record") / "short.bag"
    result = run("scripts/record.sh", str(FIXTURES / "short.tab"), str(bag), "--seed", "3")
    assert result.returncode == 0, result.stdout + result.stderr
    return bag


def test_a_recorded_bag_is_read_from_its_own_index_as_rosbags_reads_it(recorded: Path, monkeypatch) -> None:
    """drum_recording's BagWriter writes plain bags: read_bag takes the fast path, and gives what rosbags gives."""
    from test_bagreader import assert_same_streams

    from drum_learning.io import bagreader

    assert bagreader._PlainBag.read(recorded) is not None
    plain = read_bag(recorded)
    monkeypatch.setattr(bagreader._PlainBag, "read", classmethod(lambda cls, path: None))
    assert_same_streams(plain, read_bag(recorded))


def test_record_gives_a_bag_that_passes_check_bag(recorded: Path) -> None:
    assert recorded.is_file() and not Path(str(recorded) + ".partial").exists()
    result = run("scripts/check_bag.sh", str(recorded), "--json")
    assert result.returncode == 0, result.stdout + result.stderr
    report = check_bag.check(read_bag(recorded), sync_tolerance=check_bag.SYNC_TOLERANCE)
    assert report.ok and report.overall.beats == 4 and report.overall.f1_2ms == 1.0
    assert report.overall.mean_abs_error_ms <= 1.0
    assert not ros_processes()


@pytest.mark.parametrize(
    "tab, message", [("malformed.tab", "malformed.tab:5:8: unknown cell 'q'"), ("infeasible.tab", "beat")]
)
def test_bad_tab_fails_before_anything_starts(tmp_path: Path, tab: str, message: str) -> None:
    bag = tmp_path / "bad.bag"
    result = run("scripts/record.sh", str(FIXTURES / tab), str(bag))
    assert result.returncode != 0
    assert message in result.stderr, result.stderr
    assert list(tmp_path.iterdir()) == []
    assert not ros_processes()


def test_check_bag_fails_on_a_removed_audio_chunk(recorded: Path, tmp_path: Path) -> None:
    broken = tmp_path / "gap.bag"
    with rosbag.Bag(str(recorded)) as src, rosbag.Bag(str(broken), "w") as dst:
        audio = 0
        for topic, msg, t in src.read_messages(raw=True):
            audio += topic == "/drum/audio"
            if not (topic == "/drum/audio" and audio == 100):
                dst.write(topic, msg, t, raw=True)
    result = run("scripts/check_bag.sh", str(broken))
    assert result.returncode == 1
    assert "/drum/audio: 1 gap(s)" in result.stdout


def test_check_bag_fails_on_a_truncated_bag(recorded: Path, tmp_path: Path) -> None:
    truncated = tmp_path / "truncated.bag"
    truncated.write_bytes(recorded.read_bytes()[: recorded.stat().st_size // 2])
    result = run("scripts/check_bag.sh", str(truncated))
    assert result.returncode == 2
    assert "truncated.bag" in result.stderr


def payloads(bag: Path, with_clock: bool = False) -> dict[str, list[bytes]]:
    """The serialised messages of each topic, in order. /tf_static is left out (a long-lived worker's bag re-writes it
    at its start), and /clock too, unless with_clock: then its distinct ticks from the trial's start on (the
    simulator ticks in wall time while it waits, a different number of times in every run)."""
    out: dict[str, list[bytes]] = {}
    with rosbag.Bag(str(bag)) as b:
        start = next(m.start for _, m, _ in b.read_messages(topics=["/drum_sim/trial_done"]))
        for topic, msg, _ in b.read_messages(raw=True):
            if topic == "/clock" and with_clock:
                ticks = out.setdefault(topic, [])
                tick = msg[1]
                if Clock().deserialize(tick).clock >= start and (not ticks or ticks[-1] != tick):
                    ticks.append(tick)
            elif topic not in ("/clock", "/tf_static"):
                out.setdefault(topic, []).append(msg[1])
    return out


def dataset(out: Path, *extra: str) -> subprocess.CompletedProcess:
    return run(
        "scripts/generate_dataset.sh", "--out", str(out), "--trials", "4", "-j", "2", "--seed", "5", *extra, timeout=300
    )


def test_dataset_is_complete_and_deterministic(tmp_path: Path) -> None:
    first, second = tmp_path / "a", tmp_path / "b"
    for d in (first, second):
        result = dataset(d)
        assert result.returncode == 0, result.stdout + result.stderr
    rows = list(csv.DictReader(open(first / "manifest.csv")))
    assert len(rows) == 4 and all(r["ok"] == "True" for r in rows)
    for r in rows:
        a, b = payloads(first / r["bag"]), payloads(second / r["bag"])
        assert a.keys() == b.keys()
        for topic in a:
            assert a[topic] == b[topic], f"{r['name']}: {topic} differs between two runs"
    assert not ros_processes()


def test_shards_started_as_job_engines_start_them_merge_into_the_whole_dataset(tmp_path: Path) -> None:
    """Part 1 of 2 as a Slurm job array's task (--array=3-4) and part 2 as a Kubernetes Indexed Job's pod start
    it, each taking its part from the environment (--shard env) into one folder; --merge joins them."""
    from drum_learning import generate_dataset as gd

    out = tmp_path / "sharded"
    engines = {
        "slurm": {"SLURM_ARRAY_TASK_ID": "3", "SLURM_ARRAY_TASK_MIN": "3", "SLURM_ARRAY_TASK_COUNT": "2"},
        "kubernetes": {"JOB_COMPLETION_INDEX": "1", "DRUMSIM_SHARD_COUNT": "2"},
    }
    for name, env in engines.items():
        result = run(
            "scripts/generate_dataset.sh", "--out", str(out), "--trials", "4", "-j", "1", "--seed", "5",
            "--shard", "env", env=env, timeout=300,
        )  # fmt: skip
        assert result.returncode == 0, f"{name}: {result.stdout}{result.stderr}"
    shard_rows = {k: list(csv.DictReader(open(out / f"manifest-{k}-of-2.csv"))) for k in (1, 2)}
    assert [int(r["index"]) for r in shard_rows[1]] == [0, 2] and [int(r["index"]) for r in shard_rows[2]] == [1, 3]
    merged = run("scripts/generate_dataset.sh", "--merge", str(out), "--out", str(out))
    assert merged.returncode == 0, merged.stdout + merged.stderr
    rows = list(csv.DictReader(open(out / "manifest.csv")))
    assert [r["name"] for r in rows] == [s.name for s in gd.plan_trials(4, 5, [])]
    for r in rows:
        assert r["ok"] == "True"
        assert check_bag.check(read_bag(out / r["bag"]), check_bag.SYNC_TOLERANCE).ok
    assert not ros_processes()


def test_a_killed_worker_trial_is_redone(tmp_path: Path) -> None:
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        ["scripts/generate_dataset.sh", "--out", str(out), "--trials", "4", "-j", "2", "--seed", "5"],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    deadline = time.monotonic() + 120
    killed = False
    while time.monotonic() < deadline and not killed:  # kill -9 a pipeline (the simulator's) in the middle of a trial
        partials = list((out / "trials").glob("*.partial")) if (out / "trials").exists() else []
        sims = [
            line.split()[0]
            for line in ros_processes()  # this workspace's pipelines only
            if str(ROOT) in line and "trial_pipeline --serve" in line
        ]
        if partials and sims:
            os.kill(int(sims[0]), signal.SIGKILL)
            killed = True
        time.sleep(0.05)
    output = proc.communicate(timeout=300)[0]
    assert killed, output
    assert proc.returncode == 0, output
    rows = list(csv.DictReader(open(out / "manifest.csv")))
    assert len(rows) == 4 and all(r["ok"] == "True" for r in rows)
    assert not list((out / "trials").glob("*.partial"))
    for r in rows:
        assert check_bag.check(read_bag(out / r["bag"]), check_bag.SYNC_TOLERANCE).ok


def test_a_dataset_worker_and_every_thread_of_its_pipeline_run_as_batch_jobs(tmp_path: Path) -> None:
    """The pipeline's threads include its master's."""
    proc = subprocess.Popen(
        ["scripts/generate_dataset.sh", "--out", str(tmp_path / "d"), "--trials", "4", "-j", "1", "--seed", "5"],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    policies: dict[str, set[int]] = {}
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline and not policies:
            pipelines = [int(line.split()[0]) for line in ros_processes() if "trial_pipeline --serve" in line]
            try:
                for pid in pipelines:
                    worker = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
                    policies["pipeline"] = {
                        os.sched_getscheduler(int(t.name)) for t in Path(f"/proc/{pid}/task").iterdir()
                    }
                    policies["worker"] = {os.sched_getscheduler(worker)}
            except (OSError, IndexError):  # a process that ended between the listing and the look
                policies.clear()
            time.sleep(0.05)
    finally:
        output = proc.communicate(timeout=300)[0]
    assert proc.returncode == 0, output
    assert policies == {"pipeline": {os.SCHED_BATCH}, "worker": {os.SCHED_BATCH}}, output


def test_a_workers_master_is_its_pipeline_and_ros_tools_use_it(tmp_path: Path) -> None:
    """trial_pipeline --master: no rosmaster process, and rosparam and rostopic see the parameters and the nodelets'
    topics on the pipeline's own master."""
    from drum_learning.ros.rosworker import DrumWorker

    with DrumWorker(tmp_path, overrides={"drum_synth/seed": 5}) as worker:
        assert [p.name for p in worker.processes] == ["trial_pipeline"]
        env = dict(worker.env)
        seed = run("rosparam", "get", "/drum_synth/seed", env=env)
        topics = run("rostopic", "list", env=env)
        info = run("rostopic", "info", "/drum/audio", env=env)
    assert seed.returncode == 0 and seed.stdout.strip() == "5", seed.stderr
    assert topics.returncode == 0, topics.stderr
    assert {"/drum/audio", "/drum/hits", "/joint_states", "/head_camera/image_raw"} <= set(topics.stdout.split())
    assert info.returncode == 0 and "drum_msgs/AudioChunk" in info.stdout and "/drum_pipeline" in info.stdout, info


@pytest.mark.parametrize(
    "master_uri, stdin, expected",
    [
        ("http://10.1.2.3:11311", "LOAD\n", "serves on 127.0.0.1 only"),  # not the loopback
        (None, "PLAY\n", "expected LOAD"),  # a request before the parameters are said to be set
        (None, "", "expected LOAD"),  # stdin ends first
    ],
)
def test_a_pipeline_with_its_own_master_refuses_what_it_cannot_serve(tmp_path: Path, master_uri, stdin, expected):
    from drum_learning.ros.rosworker import find_executable, free_port

    env = dict(os.environ, ROS_MASTER_URI=master_uri or f"http://127.0.0.1:{free_port()}", ROS_LOG_DIR=str(tmp_path))
    pipeline = str(find_executable("drum_recording", "trial_pipeline"))
    done = subprocess.run(
        [pipeline, "--serve", "--master"], input=stdin, env=env, capture_output=True, text=True, timeout=60
    )
    assert done.returncode == 2 and expected in done.stderr, done.stderr
    assert "READY" not in done.stdout


def test_noise_free_recording_has_every_onset_at_its_sample(tmp_path: Path) -> None:
    bag = tmp_path / "quiet.bag"
    result = run("scripts/record.sh", str(FIXTURES / "short.tab"), str(bag), "--param", "drum_synth/noise_level=0")
    assert result.returncode == 0, result.stdout + result.stderr
    report = check_bag.check(read_bag(bag), sync_tolerance=0)
    assert report.sync_lags == [0] * report.overall.hits and report.ok
    assert not ros_processes()


def test_record_launch_gives_a_bag_that_passes_check_bag(tmp_path: Path, recorded: Path) -> None:
    """roslaunch drum_sim_ode record.launch: the stand-alone nodes and rosbag record, for roslaunch users. Its messages
    are byte for byte those of record.sh's nodelets (the same tab and seed), but for /clock, which ticks in wall time
    while the simulator waits: there the ticks of the trial itself."""
    bag = tmp_path / "launched.bag"
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    script = (
        f"source scripts/env.sh && drumsim_source_workspace && export ROS_MASTER_URI=http://127.0.0.1:{port} "
        f"ROS_LOG_DIR={tmp_path}/log && roslaunch -p {port} drum_sim_ode record.launch "
        f"tab:={FIXTURES / 'short.tab'} bag:={bag} seed:=3"
    )
    result = run("bash", "-c", script, timeout=120)
    assert result.returncode == 0 and bag.is_file(), result.stdout + result.stderr
    report = check_bag.check(read_bag(bag), sync_tolerance=check_bag.SYNC_TOLERANCE)
    assert report.ok and report.overall.beats == 4 and report.overall.f1_2ms == 1.0, report.failures
    assert not ros_processes()
    launched, nodelets = payloads(bag, with_clock=True), payloads(recorded, with_clock=True)
    assert launched.keys() == nodelets.keys() and "/drum/audio" in launched
    for topic in launched:
        assert launched[topic] == nodelets[topic], f"{topic} differs between record.launch and record.sh"


def test_replaying_the_hits_into_a_fresh_synth_reproduces_the_audio(recorded: Path, tmp_path: Path) -> None:
    """rosbag play of the bag's /drum/hits (and /drum_sim/trial_done) into a fresh drum_synth, recorded again."""
    replayed = tmp_path / "replay.bag"
    script = f"""
set -euo pipefail
set -m  # background jobs in their own process groups, which take SIGINT (docs/debian.md)
source scripts/env.sh
drumsim_source_workspace
port=$(python -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port
roscore -p $port > {tmp_path}/roscore.log 2>&1 & core=$!
trap 'kill -INT -- -$synth -$rec 2>/dev/null; kill -INT -- -$core; wait' EXIT
until rosparam list > /dev/null 2>&1; do sleep 0.1; done
python -m drum_learning.ros.rosworker --master $ROS_MASTER_URI --seed 3
rosrun rosbag record -O {replayed} /drum/audio __name:=replay_recorder > {tmp_path}/rec.log 2>&1 & rec=$!
rosrun drum_audio drum_synth __name:=drum_synth > {tmp_path}/synth.log 2>&1 & synth=$!
python -m drum_learning.ros.rosworker --master $ROS_MASTER_URI --wait-for-connection /drum_synth /drum/audio
rosbag play --quiet --clock --wait-for-subscribers --topics /drum/hits /drum_sim/trial_done --bags {recorded} -r 5
sleep 1
kill -INT -- -$rec; wait $rec || true
"""
    result = run("bash", "-c", script, timeout=120)
    assert replayed.is_file(), result.stdout + result.stderr
    original = read_bag(recorded).audio
    with rosbag.Bag(str(replayed)) as bag:
        chunks = sorted(
            (m.first_sample, np.asarray(m.samples, dtype=np.float32))
            for _, m, _ in bag.read_messages(topics=["/drum/audio"])
        )
    assert chunks and chunks[0][0] == original.start_sample
    again = np.concatenate([c for _, c in chunks])
    n = min(original.samples.size, again.size)
    assert n > 0.9 * original.samples.size
    assert np.array_equal(original.samples[:n], again[:n])


def test_a_trial_is_planned_before_the_one_prepared_beside_it(tmp_path: Path) -> None:
    """A trial's PLAY and the next trial's PREPARE come together: the planner plans the trial to play first, and the
    next one after it (the planner plans one tab at a time)."""
    from drum_learning.ros.rosworker import DrumWorker

    first, second = (FIXTURES / "short.tab").read_text(), (ROOT / "tabs" / "paper_pattern_a.tab").read_text()
    with DrumWorker(tmp_path / "logs", seed=3) as worker:
        worker.play(first, "first", tmp_path / "first.bag", prepare=(second, "second"))
    log = (tmp_path / "logs" / "trial_pipeline.log").read_text(errors="replace")
    played, prepared = log.find("drum_planner: playing first"), log.find("drum_planner: second (")
    assert 0 <= played < prepared, log[-2000:]
    assert "ahead of its ~play" in log[prepared:], log[-2000:]


def test_a_worker_keeps_the_tab_files_of_its_last_two_requests_only(tmp_path: Path) -> None:
    """Each request's tabs go to new files (none is written over), and the files of a request are removed once the
    pipeline has answered the request after it."""
    from drum_learning.ros.rosworker import DrumWorker

    tab = (FIXTURES / "short.tab").read_text()
    with DrumWorker(tmp_path / "logs", seed=3) as worker:
        for n in range(3):
            worker.play(tab, f"trial {n}", tmp_path / f"{n}.bag", prepare=(tab, f"trial {n + 1}"))
    tabs = sorted(p.name for p in (tmp_path / "logs").glob("*.tab"))
    assert tabs == ["play2.tab", "play3.tab", "prepare2.tab", "prepare3.tab"]
    assert all(p.read_text() == tab for p in (tmp_path / "logs").glob("*.tab"))


def test_a_tab_planned_ahead_plays_as_it_would_have(tmp_path: Path) -> None:
    """A worker that hands the planner each next tab during the trial before it records the same trials as one that
    does not, and its planner did plan them ahead."""
    from drum_learning.ros.rosworker import DrumWorker

    first, second = (FIXTURES / "short.tab").read_text(), (ROOT / "tabs" / "paper_pattern_a.tab").read_text()
    bags: dict[str, dict[str, Path]] = {}
    for way in ("in turn", "ahead"):
        out = tmp_path / way.replace(" ", "_")
        with DrumWorker(out / "logs", seed=3) as worker:
            bags[way] = {"first": out / "first.bag", "second": out / "second.bag"}
            worker.play(first, "first", bags[way]["first"], prepare=(second, "second") if way == "ahead" else None)
            worker.play(second, "second", bags[way]["second"])
        log = (out / "logs" / "trial_pipeline.log").read_text(errors="replace")
        assert ("playing second" in log and "planned ahead" in log) == (way == "ahead"), log[-2000:]
    for trial in ("first", "second"):
        assert payloads(bags["ahead"][trial]) == payloads(bags["in turn"][trial]), f"the {trial} trial differs"
    assert not ros_processes()
