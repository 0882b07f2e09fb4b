"""A private ROS master with one long-lived set of drumming nodes that plays trial after trial.

`DrumWorker` starts a ROS master on a free port bound to 127.0.0.1, loads the description and every node's
configuration, and starts drum_sim (reset between trials), drum_synth, drum_planner (its /drum_planner/play
service takes each tab) and trial_recorder (one bag per trial). `play()` records one trial to
`BAG.partial`; the caller checks it and renames it. Used by the dataset generator and the closed loop, so
that no process starts per trial. One worker per process: rospy talks to one master per process.
"""

from __future__ import annotations

import functools
import os
import signal
import socket
import subprocess
import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

NODE_CONFIGS = {  # node name -> (package, executable, config file in that package)
    "drum_sim": ("drum_sim_ode", "drum_sim", "config/sim.yaml"),
    "drum_synth": ("drum_audio", "drum_synth", "config/synth.yaml"),
    "drum_planner": ("drum_motion", "drum_planner", "config/planner.yaml"),
    "trial_recorder": ("drum_recording", "trial_recorder", None),
}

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
def package_path(package: str) -> Path:
    return Path(subprocess.run(["rospack", "find", package], check=True, capture_output=True, text=True).stdout.strip())


@functools.cache
def find_executable(package: str, executable: str) -> Path | None:
    """Where rosrun would find it (the devel space's libexec, then the package folder), or None; looked up once per
    process. The workers run nodes by path: rosrun's catkin_find costs more CPU than a trial's bag check."""
    for argv in (["catkin_find", "--without-underlays", "--libexec", package], ["rospack", "find", package]):
        try:
            out = subprocess.run(argv, capture_output=True, text=True, timeout=30)
        except (OSError, subprocess.TimeoutExpired):
            continue
        for line in out.stdout.splitlines() if out.returncode == 0 else []:
            path = Path(line.strip()) / executable
            if line.strip() and path.is_file() and os.access(path, os.X_OK):
                return path
    return None


def load_yaml(path: Path) -> Any:
    with open(path) as f:
        return yaml.safe_load(f) or {}


def set_nested(params: dict[str, Any], dotted: str, value: Any) -> None:
    """'drum_sim/camera/width' = 120 into a nested dict."""
    *parents, leaf = dotted.strip("/").split("/")
    for p in parents:
        params = params.setdefault(p, {})
    params[leaf] = value


class ManagedProcess:
    """A child in its own process group, stopped by PID: SIGINT, then SIGKILL."""

    def __init__(self, name: str, argv: list[str], env: Mapping[str, str], log_dir: Path):
        self.name = name
        self.log_path = log_dir / f"{name}.log"
        self._log = open(self.log_path, "wb")
        self.proc = subprocess.Popen(
            argv,
            env=dict(env),
            stdout=self._log,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=True,
        )

    def alive(self) -> bool:
        return self.proc.poll() is None

    def stop(self, grace_s: float = 5.0) -> None:
        if self.alive():
            try:
                os.killpg(self.proc.pid, signal.SIGINT)
                self.proc.wait(grace_s)
            except (subprocess.TimeoutExpired, ProcessLookupError):
                try:
                    os.killpg(self.proc.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                self.proc.wait()
        self._log.close()

    def tail(self, lines: int = 15) -> str:
        try:
            return "\n".join(self.log_path.read_text(errors="replace").splitlines()[-lines:])
        except OSError:
            return ""


class DrumWorker:
    """rosmaster + drum_sim + drum_synth + drum_planner + trial_recorder on 127.0.0.1:PORT."""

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
        self._done = threading.Event()
        self._last_done: Any = None

    # ------------------------------------------------------------------ life cycle
    def __enter__(self) -> DrumWorker:
        self.start()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.stop()

    def start(self, timeout_s: float = 30.0) -> None:
        os.environ.update({k: self.env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME")})
        # A bare master: roscore would add roslaunch and rosout, which nothing here reads.
        self.processes.append(
            ManagedProcess("rosmaster", ["rosmaster", "--core", "-p", str(self.port)], self.env, self.log_dir)
        )
        self._wait_for_master(timeout_s)
        import rospy  # after ROS_MASTER_URI points at our master

        from drum_msgs.msg import TrialDone

        # Before /use_sim_time is set, so that this node keeps wall time: with sim time rospy would take
        # every /clock message (hundreds per trial) in Python, and the worker only waits in wall time.
        rospy.init_node("drum_worker", anonymous=True, disable_signals=True)
        self._upload_params()
        for name, (package, executable, _) in NODE_CONFIGS.items():
            path = find_executable(package, executable)
            if path is None:
                raise WorkerError(f"{package}/{executable} is not built (scripts/setup.sh builds the workspace)")
            self.processes.append(ManagedProcess(name, [str(path), f"__name:={name}"], self.env, self.log_dir))
        rospy.Subscriber("/drum_sim/trial_done", TrialDone, self._on_done, queue_size=10)
        for service in ("/drum_planner/play", "/trial_recorder/start", "/trial_recorder/stop"):
            self._wait_for_service(service, timeout_s)
        # The synth has no service: wait until it hears the simulator and the recorder hears it.
        self._wait_for_connections("/drum_synth", ["/drum/hits", "/drum/audio"], timeout_s)

    def stop(self) -> None:
        for p in reversed(self.processes):
            p.stop()
        self.processes.clear()

    def check_alive(self) -> None:
        for p in self.processes:
            if not p.alive():
                raise WorkerError(f"{p.name} exited with {p.proc.returncode}; its log ({p.log_path}) ends:\n{p.tail()}")

    # ------------------------------------------------------------------ trials
    def play(self, tab_text: str, source: str, bag_partial: Path, timeout_s: float = 120.0) -> TrialOutcome:
        """Records one trial of the tab into bag_partial (left in place even when the trial fails)."""
        import rospy

        from drum_msgs.srv import PlayTab, StartRecording, StopRecording

        self.check_alive()
        started = rospy.ServiceProxy("/trial_recorder/start", StartRecording)(path=str(bag_partial))
        if not started.ok:
            raise WorkerError(started.message)
        self._done.clear()
        reply = rospy.ServiceProxy("/drum_planner/play", PlayTab)(tab_text=tab_text, source=source)
        if not reply.ok:
            rospy.ServiceProxy("/trial_recorder/stop", StopRecording)(until=rospy.Time(0), timeout=0.0)
            raise TabRejected(reply.message)
        deadline = time.monotonic() + timeout_s
        while not self._done.wait(0.05):
            self.check_alive()
            if time.monotonic() > deadline:
                raise WorkerError(f"{source}: the trial did not finish within {timeout_s:.0f} s of wall time")
        done = self._last_done
        stopped = rospy.ServiceProxy("/trial_recorder/stop", StopRecording)(until=done.end, timeout=30.0)
        if not stopped.ok:
            raise WorkerError(stopped.message)
        return TrialOutcome(start_ns=done.start.to_nsec(), end_ns=done.end.to_nsec(), messages=stopped.messages)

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
            if "/drum_sim" in subscribers and self._trajectory_pub.get_num_connections() >= len(subscribers):
                break
            if time.monotonic() > deadline:
                rospy.ServiceProxy("/trial_recorder/stop", StopRecording)(until=rospy.Time(0), timeout=0.0)
                raise WorkerError(f"/drum_sim did not subscribe to {topic} within {subscriber_timeout_s:.0f} s")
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

    def _on_done(self, msg: Any) -> None:
        self._last_done = msg
        self._done.set()

    # ------------------------------------------------------------------ set-up
    def _wait_for_master(self, timeout_s: float) -> None:
        import rosgraph

        master = rosgraph.Master("/drum_worker", master_uri=self.env["ROS_MASTER_URI"])
        deadline = time.monotonic() + timeout_s
        while True:
            try:
                master.getPid()
                return
            except Exception:
                if time.monotonic() > deadline or not self.processes[0].alive():
                    raise WorkerError(f"no ROS master on port {self.port}:\n{self.processes[0].tail()}") from None
                time.sleep(0.1)

    def _wait_for_service(self, service: str, timeout_s: float) -> None:
        import rospy

        deadline = time.monotonic() + timeout_s
        while True:
            self.check_alive()
            try:
                rospy.wait_for_service(service, timeout=0.5)
                return
            except rospy.ROSException:
                if time.monotonic() > deadline:
                    raise WorkerError(f"{service} did not come up within {timeout_s:.0f} s") from None

    def _wait_for_connections(self, node: str, topics: list[str], timeout_s: float) -> None:
        wait_for_connections(self.env["ROS_MASTER_URI"], node, topics, timeout_s, alive=self.check_alive)

    def _upload_params(self) -> None:
        upload_parameters(self.env["ROS_MASTER_URI"], drum_parameters(self.seed, self.overrides, one_trial=False))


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


def drum_parameters(seed: int, overrides: Mapping[str, Any], one_trial: bool) -> dict[str, Any]:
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
    params["drum_sim"]["exit_when_done"] = one_trial
    params["drum_synth"]["seed"] = seed
    params["trial_recorder"] = {"topics": RECORDED_TOPICS, "latched_topics": ["/tf_static"]}
    for key, value in overrides.items():
        set_nested(params, key, value)
    return params


def upload_parameters(master_uri: str, params: Mapping[str, Any]) -> None:
    import rosgraph

    master = rosgraph.Master("/drumsim_params", master_uri=master_uri)
    for key, value in params.items():
        master.setParam("/" + key, value)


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
    into a running master (what scripts/record.sh does before it starts the nodes)."""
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
    upload_parameters(args.master, drum_parameters(args.seed, parse_overrides(args.param), one_trial=True))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
