"""A private ROS master with one long-lived drumming pipeline that plays trial after trial.

`DrumWorker` starts drum_recording's `trial_pipeline --serve --master` on a free port of 127.0.0.1: its own ROS master
(the Master API in C++, where a Python rosmaster cost each worker 0.11 s of CPU before its first trial), then, once
this process has set the description and every node's configuration on it, the recorder, the synth, the simulator
(reset between trials) and the planner as nodelets of one process, so that messages pass between them as shared
pointers.
`play()` hands it a tab and records one trial to `BAG.partial` (one request line on its stdin, one answer line on its
stdout); the caller checks the bag and renames it. `play_trajectory()` (a raw trajectory, no planner) talks to the
nodelets over ROS itself, with rospy. Used by the dataset generator and the closed loop, so that no process starts
per trial. One worker per process: rospy talks to one master per process.
"""

from __future__ import annotations

import functools
import os
import select
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

NODE_CONFIGS = {  # node (and nodelet) name -> (package, stand-alone executable, config file in that package)
    "drum_sim": ("drum_sim_ode", "drum_sim", "config/sim.yaml"),
    "drum_synth": ("drum_audio", "drum_synth", "config/synth.yaml"),
    "drum_planner": ("drum_motion", "drum_planner", "config/planner.yaml"),
    "trial_recorder": ("drum_recording", "trial_recorder", "config/trial_recorder.yaml"),
}

PIPELINE_NODE = "/drum_pipeline"  # trial_pipeline's node: the master lists its nodelets' subscriptions under it

RECORDED_TOPICS = [
    "/clock",
    "/joint_states",
    "/head_camera/image_raw",
    "/head_camera/camera_info",
    "/tf",
    "/tf_static",
    "/drum_sim/joint_trajectory",
    "/drum/score",
    "/drum/hits",
    "/drum/audio",
    "/drum_sim/trial_done",
]


class WorkerError(RuntimeError):
    """A node died, a service refused, or a trial did not finish."""


class TabRejected(WorkerError):
    """The planner refused the tab (its message says why); the nodes are fine."""


@dataclass
class TrialOutcome:
    start_ns: int
    end_ns: int
    messages: int


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@functools.cache
def _rospack() -> Any:
    import rospkg

    return rospkg.RosPack()  # it crawls ROS_PACKAGE_PATH once, then answers from its cache


@functools.cache
def package_path(package: str) -> Path:
    """A package's folder, as `rospack find` gives it. Looked up in this process: a dataset worker started a
    `rospack` per package and a `catkin_find`, and those cost it more CPU than its first trial's check."""
    import rospkg

    try:
        return Path(_rospack().get_path(package))
    except rospkg.ResourceNotFound:
        raise WorkerError(
            f"no ROS package {package} on ROS_PACKAGE_PATH ({os.environ.get('ROS_PACKAGE_PATH', '')}): "
            "source the workspace (scripts/setup.sh builds it)"
        ) from None


@functools.cache
def find_executable(package: str, executable: str) -> Path | None:
    """Where rosrun would find it, or None: lib/PACKAGE of each workspace on CMAKE_PREFIX_PATH (catkin_find
    --libexec), then the package's folder. The package's folder is looked up only when no workspace has it: that
    look-up crawls ROS_PACKAGE_PATH (20 ms of a worker's start, before its pipeline could start)."""
    prefixes = [p for p in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep) if p]
    for folder in (Path(p) / "lib" / package for p in prefixes):
        path = folder / executable
        if path.is_file() and os.access(path, os.X_OK):
            return path
    try:
        path = package_path(package) / executable
    except WorkerError:
        return None
    return path if path.is_file() and os.access(path, os.X_OK) else None


def load_yaml(path: Path) -> Any:
    with open(path) as f:  # libyaml's parser where PyYAML has it: the same values, 8 times faster than PyYAML's own
        return yaml.load(f, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader)) or {}


def set_nested(params: dict[str, Any], dotted: str, value: Any) -> None:
    """'drum_sim/camera/width' = 120 into a nested dict."""
    *parents, leaf = dotted.strip("/").split("/")
    for p in parents:
        params = params.setdefault(p, {})
    params[leaf] = value


class ManagedProcess:
    """A child in its own process group, stopped by PID: SIGTERM, then SIGKILL. With pipes, its stdin and stdout are
    pipes to this process (its stderr alone goes to the log), and stop() first closes its stdin. Not SIGINT: a
    program started from a shell's background job (`generate_dataset.sh ... &`) inherits SIGINT ignored, and a
    Python child keeps it so; each worker's stop then waited out its whole grace."""

    def __init__(self, name: str, argv: list[str], env: Mapping[str, str], log_dir: Path, pipes: bool = False):
        self.name = name
        self.log_path = log_dir / f"{name}.log"
        self._log = open(self.log_path, "ab")  # a restarted worker keeps what the one before it said
        self.proc = subprocess.Popen(
            argv,
            env=dict(env),
            stdout=subprocess.PIPE if pipes else self._log,
            stderr=self._log if pipes else subprocess.STDOUT,
            stdin=subprocess.PIPE if pipes else subprocess.DEVNULL,
            start_new_session=True,
        )

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, grace_s: float = 5.0) -> None:
        if self.proc.stdin and not self.proc.stdin.closed:
            try:
                self.proc.stdin.close()  # a serving pipeline's end of requests: it exits
                # Its stdout ends as it exits: Popen.wait's polling, from 0.5 ms up to 50 ms apart, took 30 ms.
                deadline = time.monotonic() + grace_s
                out = self.proc.stdout
                while out and (left := deadline - time.monotonic()) > 0:
                    readable = select.select([out], [], [], left)[0]
                    if readable and not os.read(out.fileno(), 65536):
                        break  # its end: the pipeline has exited
                self.proc.wait(max(0.0, deadline - time.monotonic()))
            except (OSError, ValueError, subprocess.TimeoutExpired):
                pass
        if self.alive():
            try:
                os.killpg(self.proc.pid, signal.SIGTERM)
                self.proc.wait(grace_s)
            except (subprocess.TimeoutExpired, ProcessLookupError):
                try:
                    os.killpg(self.proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                self.proc.wait()
        if self.proc.stdout:
            self.proc.stdout.close()
        self._log.close()

    def tail(self, lines: int = 15) -> str:
        try:
            return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-lines:])
        except OSError:
            return ""


class DrumWorker:
    """trial_pipeline, its own master on 127.0.0.1:PORT and the drum_sim, drum_synth, drum_planner and trial_recorder
    nodelets."""

    def __init__(self, log_dir: Path, overrides: Mapping[str, Any] | None = None, seed: int = 0):
        self.log_dir = Path(log_dir)
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.overrides = dict(overrides or {})
        self.seed = seed
        self.port = free_port()
        self.env = dict(
            os.environ,
            ROS_MASTER_URI=f"http://127.0.0.1:{self.port}",
            ROS_IP="127.0.0.1",
            ROS_HOSTNAME="127.0.0.1",
            ROS_LOG_DIR=str(self.log_dir / "ros"),
        )
        self.processes: list[ManagedProcess] = []
        self._pipeline: ManagedProcess | None = None
        self._answers = b""
        self._rospy = False
        self._done = threading.Event()
        self._last_done: Any = None
        self._requests = 0  # PLAY requests sent
        self._tab_files: list[list[Path]] = []  # the tab files of the last two requests, oldest first

    # ------------------------------------------------------------------ life cycle
    def __enter__(self) -> DrumWorker:
        self.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.stop()

    def start(self, timeout_s: float = 30.0) -> None:
        path = find_executable("drum_recording", "trial_pipeline")
        if path is None:
            raise WorkerError("drum_recording/trial_pipeline is not built (scripts/setup.sh builds the workspace)")
        self._pipeline = ManagedProcess(
            "trial_pipeline", [str(path), "--serve", "--master"], self.env, self.log_dir, pipes=True
        )
        self.processes.append(self._pipeline)
        if self._answer(timeout_s, "trial_pipeline's master did not start") != ["MASTER"]:
            raise WorkerError(
                f"trial_pipeline did not say MASTER; its log ({self._pipeline.log_path}) ends:\n{self._pipeline.tail()}"
            )
        upload_parameters(self.env["ROS_MASTER_URI"], drum_parameters(self.seed, self.overrides), timeout_s)
        self._pipeline.proc.stdin.write(b"LOAD\n")
        self._pipeline.proc.stdin.flush()
        ready = self._answer(timeout_s, "trial_pipeline did not load its nodelets")
        if ready != ["READY"]:
            raise WorkerError(f"trial_pipeline said {ready!r} instead of READY")

    def stop(self) -> None:
        for p in reversed(self.processes):
            p.stop()
        self.processes.clear()

    def check_alive(self) -> None:
        for p in self.processes:
            if not p.alive():
                raise WorkerError(f"{p.name} exited with {p.proc.returncode}; its log ({p.log_path}) ends:\n{p.tail()}")

    # ------------------------------------------------------------------ trials
    def play(
        self,
        tab_text: str,
        source: str,
        bag_partial: Path,
        timeout_s: float = 120.0,
        prepare: tuple[str, str] | None = None,
    ) -> TrialOutcome:
        """Records one trial of the tab into bag_partial (left in place even when the trial fails). prepare: the
        (tab text, source) of the trial to come, which the planner then plans while the simulator runs this one."""
        self.check_alive()
        # Each request's tabs in files of their own, new ones: a file written over is cut first, and cutting a file
        # waits for the file system's journal, 8 ms a trial (two files) with the bags being written beside them,
        # all of it on the way from one trial to the next.
        self._requests += 1
        tab_file = self.log_dir / f"play{self._requests}.tab"
        tab_file.write_text(tab_text)
        files = [tab_file]
        requests = ["\t".join(("PLAY", str(bag_partial), str(tab_file), source.replace("\t", " ")))]
        if prepare is not None:
            next_file = self.log_dir / f"prepare{self._requests}.tab"
            next_file.write_text(prepare[0])
            files.append(next_file)
            requests.append("\t".join(("PREPARE", str(next_file), prepare[1].replace("\t", " "))))
        self._pipeline.proc.stdin.write("".join(r + "\n" for r in requests).encode())
        self._pipeline.proc.stdin.flush()
        # The files of the request two before this one, removed while this trial plays: the pipeline read them before
        # it answered the request after them (it reads a PLAY's tab before it answers it, and a PREPARE's before the
        # next request line).
        self._tab_files.append(files)
        if len(self._tab_files) > 2:
            for old in self._tab_files.pop(0):
                old.unlink(missing_ok=True)
        answer = self._answer(timeout_s + 30.0, f"{source}: the trial did not finish")
        if answer[0] == "OK" and len(answer) == 4:
            return TrialOutcome(start_ns=int(answer[1]), end_ns=int(answer[2]), messages=int(answer[3]))
        if answer[0] == "REJECTED":
            raise TabRejected(answer[1])
        raise WorkerError(answer[1] if len(answer) > 1 else f"trial_pipeline answered {answer!r}")

    def _answer(self, timeout_s: float, what: str) -> list[str]:
        """The pipeline's next answer line, split at tabs; WorkerError when it dies or takes longer than timeout_s."""
        out = self._pipeline.proc.stdout
        deadline = time.monotonic() + timeout_s
        while b"\n" not in self._answers:
            self.check_alive()
            left = deadline - time.monotonic()
            if left <= 0:
                raise WorkerError(
                    f"{what} within {timeout_s:.0f} s of wall time; {self._pipeline.log_path} ends:\n"
                    f"{self._pipeline.tail()}"
                )
            if select.select([out], [], [], min(left, 0.5))[0]:
                chunk = os.read(out.fileno(), 65536)
                if not chunk:
                    self._pipeline.proc.wait(5)
                    self.check_alive()
                self._answers += chunk
        line, _, self._answers = self._answers.partition(b"\n")
        return line.decode(errors="replace").split("\t")

    def play_trajectory(
        self, trajectory_msg: Any, bag_partial: Path, timeout_s: float = 120.0, subscriber_timeout_s: float = 30.0
    ) -> TrialOutcome:
        """Records one trial driven by a raw trajectory_msgs/JointTrajectory (no planner, so no /drum/score) into
        bag_partial: published on /drum_sim/joint_trajectory once the simulator and the recorder are subscribed,
        then the same wait for trial_done as play()."""
        import rospy
        from trajectory_msgs.msg import JointTrajectory

        from drum_msgs.srv import StartRecording, StopRecording

        self.check_alive()
        self._init_rospy()
        if getattr(self, "_trajectory_pub", None) is None:
            self._trajectory_pub = rospy.Publisher("/drum_sim/joint_trajectory", JointTrajectory, queue_size=1)
        started = rospy.ServiceProxy("/trial_recorder/start", StartRecording)(path=str(bag_partial))
        if not started.ok:
            raise WorkerError(started.message)
        import rosgraph

        master = rosgraph.Master("/drum_worker", master_uri=self.env["ROS_MASTER_URI"])
        topic = "/drum_sim/joint_trajectory"
        deadline = time.monotonic() + subscriber_timeout_s
        while True:  # until drum_sim subscribes and every subscriber the master lists (the recorder too) is connected
            self.check_alive()
            try:
                subscribers = next((s for t, s in master.getSystemState()[1] if t == topic), [])
            except Exception:
                subscribers = []
            if PIPELINE_NODE in subscribers and self._trajectory_pub.get_num_connections() >= len(subscribers):
                break
            if time.monotonic() > deadline:
                rospy.ServiceProxy("/trial_recorder/stop", StopRecording)(until=rospy.Time(0), timeout=0.0)
                raise WorkerError(
                    f"{PIPELINE_NODE} (the simulator) did not subscribe to {topic} within {subscriber_timeout_s:.0f} s"
                )
            time.sleep(0.02)
        self._done.clear()
        self._trajectory_pub.publish(trajectory_msg)
        deadline = time.monotonic() + timeout_s
        while not self._done.wait(0.05):
            self.check_alive()
            if time.monotonic() > deadline:
                rospy.ServiceProxy("/trial_recorder/stop", StopRecording)(until=rospy.Time(0), timeout=0.0)
                raise WorkerError(
                    f"{bag_partial.name}: no trial_done within {timeout_s:.0f} s of wall time; was the "
                    f"trajectory rejected? ({self.log_dir / 'drum_sim.log'} says why)"
                )
        done = self._last_done
        stopped = rospy.ServiceProxy("/trial_recorder/stop", StopRecording)(until=done.end, timeout=30.0)
        if not stopped.ok:
            raise WorkerError(stopped.message)
        return TrialOutcome(start_ns=done.start.to_nsec(), end_ns=done.end.to_nsec(), messages=stopped.messages)

    def _init_rospy(self) -> None:
        """This process as a rospy node on the worker's master, the first time a trial needs one."""
        if self._rospy:
            return
        os.environ.update({k: self.env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME")})
        import rospy

        from drum_msgs.msg import TrialDone

        # This node keeps wall time (rospy reads /use_sim_time once, in init_node): with sim time it would take every
        # /clock message in Python, and the worker only waits in wall time. The nodelets read it long before.
        rospy.set_param("/use_sim_time", False)
        rospy.init_node("drum_worker", anonymous=True, disable_signals=True)
        rospy.set_param("/use_sim_time", True)
        rospy.Subscriber("/drum_sim/trial_done", TrialDone, self._on_done, queue_size=10)
        for service in ("/trial_recorder/start", "/trial_recorder/stop"):
            rospy.wait_for_service(service, timeout=30.0)
        self._rospy = True

    def _on_done(self, msg: Any) -> None:
        self._last_done = msg
        self._done.set()


def wait_for_connections(master_uri: str, node: str, topics: list[str], timeout_s: float, alive=lambda: None) -> None:
    """Until `node` has a live connection on every one of `topics` (its bus info, as rosnode info shows)."""
    from xmlrpc.client import ServerProxy

    import rosgraph
    import rosnode

    master = rosgraph.Master("/drumsim_wait", master_uri=master_uri)
    deadline = time.monotonic() + timeout_s
    while True:
        alive()
        try:
            info = ServerProxy(rosnode.get_api_uri(master, node, skip_cache=True)).getBusInfo("/drumsim_wait")
            connected = {c[4] for c in info[2] if c[5]}  # (id, peer, direction, transport, topic, connected)
        except Exception:
            connected = set()
        if all(t in connected for t in topics):
            return
        if time.monotonic() > deadline:
            raise WorkerError(f"{node} did not connect to {' '.join(topics)} within {timeout_s:.0f} s")
        time.sleep(0.05)


def drum_parameters(seed: int, overrides: Mapping[str, Any]) -> dict[str, Any]:
    """Every parameter of a recording: the description, each node's config file, then the overrides."""
    description = package_path("drum_description")
    params: dict[str, Any] = {
        "use_sim_time": True,
        "robot_description": (description / "urdf" / "drummer.urdf").read_text(),
        "kit_description": (description / "config" / "kit.yaml").read_text(),
        "ready_pose": load_yaml(description / "config" / "ready_pose.yaml"),
    }
    params.update(load_yaml(description / "config" / "joint_limits.yaml"))
    for name, (package, _, config) in NODE_CONFIGS.items():
        params[name] = load_yaml(package_path(package) / config) if config else {}
    params["drum_sim"]["wait_for_subscribers"] = [
        "/drum/hits",
        "/joint_states",
        "/head_camera/image_raw",
        "/drum_sim/trial_done",
    ]
    params["drum_synth"]["seed"] = seed
    params["trial_recorder"].update(topics=RECORDED_TOPICS, latched_topics=["/tf_static"])
    params["trial_recorder"]["grace"] = 0.0  # every recorded publisher is a nodelet of the recorder's trial_pipeline
    for key, value in overrides.items():
        set_nested(params, key, value)
    return params


def upload_parameters(master_uri: str, params: Mapping[str, Any], timeout_s: float = 0.0) -> None:
    """Sets every parameter on the master, waiting up to timeout_s for it to answer first."""
    from xmlrpc.client import Error, ServerProxy  # the master's own API: rosgraph's import cost more than the calls

    caller = "/drumsim_params"
    master = ServerProxy(master_uri)
    deadline = time.monotonic() + timeout_s
    while True:
        try:
            master.getPid(caller)
            break
        except (OSError, Error):
            if time.monotonic() > deadline:
                raise WorkerError(f"no ROS master answers at {master_uri}") from None
            time.sleep(0.005)  # a refused connection costs little; the master answers about 0.11 s after its start
    for key, value in params.items():
        code, message, _ = master.setParam(caller, "/" + key, value)
        if code != 1:
            raise WorkerError(f"the master at {master_uri} refused /{key}: {message}")


def parse_overrides(items: list[str]) -> dict[str, Any]:
    """['drum_sim/camera/width=120', ...] -> {'drum_sim/camera/width': 120}, values read as YAML."""
    overrides = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            raise SystemExit(f"--param {item}: expected name=value, e.g. drum_sim/camera/width=120")
        overrides[key] = yaml.safe_load(value)
    return overrides


def main(argv: list[str] | None = None) -> int:
    """`python -m drum_learning.ros.rosworker --master URI [--seed N] [--param k=v ...]`: load one trial's parameters
    into a running master, once it answers (what scripts/record.sh does before it starts the pipeline)."""
    import argparse

    parser = argparse.ArgumentParser(description=main.__doc__)
    parser.add_argument("--master", required=True, help="ROS master URI, e.g. http://127.0.0.1:11411")
    parser.add_argument("--seed", type=int, default=0, help="noise seed of the synth (default 0)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE", help="override (repeatable)")
    parser.add_argument(
        "--wait-for-connection",
        nargs=2,
        metavar=("NODE", "TOPIC"),
        help="instead: wait until NODE has a live connection on TOPIC (e.g. /drum_synth /drum/audio)",
    )
    args = parser.parse_args(argv)
    if args.wait_for_connection:
        wait_for_connections(args.master, args.wait_for_connection[0], [args.wait_for_connection[1]], 30.0)
        return 0
    try:
        upload_parameters(args.master, drum_parameters(args.seed, parse_overrides(args.param)), timeout_s=30.0)
    except WorkerError as err:
        print(f"rosworker: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
