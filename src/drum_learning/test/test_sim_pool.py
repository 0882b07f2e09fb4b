"""evaluation.sim_pool.run_jobs: the simulator worker pool (one process per worker) with a stand-in worker: results,
hits relative to TrialDone.start, a worker killed mid-trial is replaced and its trial redone, a refusal is a failed
trial and not a dead worker, a worker that cannot start fails the run by name."""

from pathlib import Path

import numpy as np
import pytest

from drum_learning.evaluation.sim_pool import SimJob, run_jobs
from drum_learning.evaluation.tabs import ClosedLoopError
from drum_learning.io.bagreader import ARM_JOINTS
from drum_learning.motion.kinematics import Description
from drum_learning.motion.trajectory import make_trajectory

FAKE = "fakeworker:FakeWorker"


@pytest.fixture(scope="module")
def trajectory():
    lim = Description.find(ARM_JOINTS).limits
    t = np.arange(50) / 50
    return make_trajectory(t, np.tile(lim.ready, (50, 1)), lim)


def test_jobs_run_on_two_workers_and_a_dead_one_is_replaced(tmp_path: Path, trajectory) -> None:
    jobs = [
        SimJob("a", "trajectory", trajectory=trajectory),
        SimJob("crash_b", "trajectory", trajectory=trajectory),
        SimJob("c", "tab", tab_text="title: t\n", keep_bag=True),
        SimJob("d", "tab", tab_text="refuse\n"),
    ]
    results = run_jobs(jobs, tmp_path, workers=2, progress=False, factory=FAKE)
    assert set(results) == {"a", "crash_b", "c", "d"}
    for name in ("a", "crash_b", "c"):
        r = results[name]
        assert r.ok, r.message
        np.testing.assert_allclose(r.hits.time_s, [0.2, 0.45], atol=1e-9)  # relative to TrialDone.start
        assert r.hits.drum.tolist() == ["SD", "HH"] and r.joint_position.shape[1] == 14
    assert (tmp_path / "bags" / "crashed_once").exists()  # crash_b's first worker died
    assert results["c"].bag and Path(results["c"].bag).is_file()  # kept
    assert not (tmp_path / "bags" / "a.bag").exists()  # read, then deleted
    assert not results["d"].ok and results["d"].message.startswith("refused:")
    assert not list((tmp_path / "bags").glob("*.partial"))


def test_a_worker_that_cannot_start_fails_the_run(tmp_path: Path, trajectory, monkeypatch) -> None:
    monkeypatch.setenv("FAKE_WORKER_FAIL_START", "1")
    with pytest.raises(ClosedLoopError, match="could not start.*roscore did not come up"):
        run_jobs([SimJob("a", "trajectory", trajectory=trajectory)], tmp_path, workers=1, progress=False, factory=FAKE)
