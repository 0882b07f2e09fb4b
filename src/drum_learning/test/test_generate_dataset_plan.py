"""The dataset plan: deterministic per seed, disjoint shards, manifests merged in order."""

import csv
import json
from pathlib import Path

from drum_learning import generate_dataset as gd


def test_plan_is_deterministic_and_mixes_kinds(tmp_path: Path) -> None:
    tabs = [tmp_path / "a.tab", tmp_path / "b.tab"]
    plan = gd.plan_trials(7, 3, tabs)
    assert plan == gd.plan_trials(7, 3, tabs)
    assert plan != gd.plan_trials(7, 4, tabs)
    assert [s.kind for s in plan] == ["tab", "paper", "groove"] * 2 + ["tab"]
    assert [Path(s.source).stem for s in plan if s.kind == "tab"] == ["a", "b", "a"]
    assert len({s.name for s in plan}) == 7
    assert all(s.kind != "tab" for s in gd.plan_trials(4, 3, []))


def test_every_worker_gets_its_share_of_each_kind_in_index_order() -> None:
    specs = gd.plan_trials(72, 11, [], ("paper", "groove"))
    for jobs in (2, 3, 5):
        assigned = gd.assign_trials(specs, jobs)
        assert sorted(s.index for w in assigned.values() for s in w) == list(range(72))
        for trials in assigned.values():
            assert [s.index for s in trials] == sorted(s.index for s in trials)
            for kind in ("paper", "groove"):  # 36 of each kind: as even a share as there can be
                assert 36 // jobs <= sum(s.kind == kind for s in trials) <= -(-36 // jobs)
    assert gd.assign_trials(specs, 2) == gd.assign_trials(list(specs), 2)


def test_schemes_are_selectable(tmp_path: Path) -> None:
    plan = gd.plan_trials(6, 3, [tmp_path / "a.tab"], ("paper", "human"))
    assert [s.kind for s in plan] == ["tab", "paper", "human"] * 2
    assert all("--scheme human" in s.source for s in plan if s.kind == "human")
    assert gd.parse_schemes("human") == ("human",)
    for bad in ("", "paper,fast"):
        try:
            gd.parse_schemes(bad)
        except gd.argparse.ArgumentTypeError as e:
            assert "paper, groove, human" in str(e)
        else:
            raise AssertionError(f"--schemes '{bad}' accepted")


def test_shards_are_disjoint_and_cover_the_plan() -> None:
    plan = gd.plan_trials(10, 1, [])
    shards = [[s for s in plan if s.index % 3 == k - 1] for k in (1, 2, 3)]
    assert sorted(s.index for shard in shards for s in shard) == list(range(10))


def test_merge_joins_shard_manifests_in_index_order(tmp_path: Path) -> None:
    for k, indices in ((1, [0, 2]), (2, [1])):
        d = tmp_path / f"shard{k}"
        (d / "trials").mkdir(parents=True)
        specs = [gd.TrialSpec(i, f"{i:05d}_x", "paper", "gen", i) for i in indices]
        for s in specs:
            (d / "trials" / f"{s.name}.bag").write_bytes(b"")
            (d / "trials" / f"{s.name}.json").write_text(
                json.dumps(
                    dict(
                        index=s.index,
                        name=s.name,
                        kind=s.kind,
                        source=s.source,
                        seed=s.seed,
                        duration_s=3.5,
                        beats=8,
                        hits=8,
                        f1_2ms=1.0,
                        mean_abs_error_ms=0.1,
                        ok=True,
                        bag=f"trials/{s.name}.bag",
                        problems="",
                    )
                )
            )
        gd.write_manifest(d, specs, f"manifest-{k}-of-2.csv")
    merged = gd.merge([tmp_path / "shard1", tmp_path / "shard2"], tmp_path / "all")
    with open(merged) as f:
        rows = list(csv.DictReader(f))
    assert [int(r["index"]) for r in rows] == [0, 1, 2]
    assert all(Path(r["bag"]).is_file() for r in rows)


def test_shard_argument_is_checked() -> None:
    assert gd.parse_shard("2/4") == (2, 4)
    for bad in ("0/4", "5/4", "x"):
        try:
            gd.parse_shard(bad)
        except Exception as err:
            assert "--shard" in str(err)
        else:
            raise AssertionError(bad)


def test_a_slurm_array_task_is_its_part_counted_from_the_arrays_first_index() -> None:
    env = {"SLURM_ARRAY_TASK_ID": "12", "SLURM_ARRAY_TASK_MIN": "10", "SLURM_ARRAY_TASK_COUNT": "4"}
    assert gd.shard_from_environment(env) == (3, 4)


def test_a_kubernetes_indexed_pod_is_its_index_plus_one() -> None:
    assert gd.shard_from_environment({"JOB_COMPLETION_INDEX": "0", "DRUMSIM_SHARD_COUNT": "8"}) == (1, 8)


def test_a_shard_environment_that_is_incomplete_or_out_of_range_is_named() -> None:
    cases = {
        "DRUMSIM_SHARD_COUNT": {"JOB_COMPLETION_INDEX": "0"},
        "is not one of 2": {"DRUMSIM_SHARD_INDEX": "2", "DRUMSIM_SHARD_COUNT": "2"},
        "none of SLURM_ARRAY_TASK_ID": {},
    }
    for expected, env in cases.items():
        try:
            gd.shard_from_environment(env)
        except gd.argparse.ArgumentTypeError as err:
            assert expected in str(err) and "--shard env" in str(err), str(err)
        else:
            raise AssertionError(f"{env} accepted")


def test_a_generated_trial_is_the_tab_random_tab_writes_for_its_scheme_and_seed(tmp_path: Path) -> None:
    from drum_learning.data.random_tabs import SCHEMES, generator, random_tab

    for kind, options in SCHEMES.items():
        for seed in (0, 7, 123457):
            out = tmp_path / f"{kind}_{seed}.tab"
            assert generator().main([str(out), "--seed", str(seed), "--no-check", *options]) == 0
            assert random_tab(kind, seed) == out.read_text(), (kind, seed)
    assert random_tab("paper", 1) != random_tab("paper", 2)


def test_the_pipeline_is_found_in_the_devel_space_and_a_missing_package_is_named() -> None:
    from drum_learning.ros import rosworker

    path = rosworker.find_executable("drum_recording", "trial_pipeline")
    assert path is not None and path.parent.name == "drum_recording" and path.parent.parent.name == "lib"
    assert rosworker.find_executable("drum_recording", "no_such_program") is None
    assert rosworker.package_path("drum_description").joinpath("urdf", "drummer.urdf").is_file()
    try:
        rosworker.package_path("no_such_package")
    except rosworker.WorkerError as e:
        assert "no_such_package" in str(e) and "ROS_PACKAGE_PATH" in str(e)
    else:
        raise AssertionError("a missing package was not named")
