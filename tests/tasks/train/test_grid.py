"""Run ids: what changes a trained model changes every id; what does not, changes none."""

from dataclasses import replace

import pytest

from tasks.config import Config, load_config
from tasks.train.grid import describe_plan, expand_grid, why_train
from tests.conftest import CONFIGS


def ids(config: Config, version: str = "v1") -> list[str]:
    return [r.run_id for r in expand_grid(config, version)]


def with_section(config: Config, section: str, **values) -> Config:
    return config.model_copy(update={section: getattr(config, section).model_copy(update=values)})


@pytest.mark.parametrize(
    "change",
    [
        {"epochs": 3},
        {"patience": 7},
        {"max_train_windows": 601},
        {"max_validation_windows": 299},
        {"learning_rate": 5e-4},
        {"batch_size": 64},
        {"grad_clip_norm": 0.0},
    ],
)
def test_changing_a_train_setting_changes_every_run_id(change):
    smoke = load_config(CONFIGS / "smoke.toml")
    before, after = ids(smoke), ids(with_section(smoke, "train", **change))
    assert len(before) == len(after) == 20
    assert not set(before) & set(after)


def test_report_executor_device_and_threads_change_no_run_id():
    smoke = load_config(CONFIGS / "smoke.toml")
    changed = with_section(smoke, "report", track_windows=9, headline_rows=3)
    changed = with_section(changed, "executor", workers=1)
    changed = with_section(changed, "train", threads=2)
    assert ids(changed) == ids(smoke)


def test_targets_data_version_and_spec_are_part_of_the_id():
    smoke = load_config(CONFIGS / "smoke.toml")
    runs = expand_grid(smoke, "v1")
    assert {r.spec.target for r in runs} == {"absolute", "residual"}
    assert len({r.run_id for r in runs}) == len(runs)  # target is in the id
    assert not set(ids(smoke, "v1")) & set(ids(smoke, "v2"))


def test_the_plan_says_why_a_run_is_to_be_trained():
    smoke = load_config(CONFIGS / "smoke.toml")
    run = expand_grid(smoke, "v1")[0]
    later = expand_grid(with_section(smoke, "train", epochs=5), "v2")
    earlier = {
        "data_version": "v1",
        "code_version": run.code_version,
        "train_settings": run.train_settings,
    }
    assert why_train(run, "v1", None) == "new spec"
    assert why_train(later[0], "v2", earlier) == "data version v1 → v2; train.epochs 2 → 5"
    assert why_train(run, "v1", earlier | {"code_version": "old"}) == "training code changed"


def test_the_lanes_context_adds_runs_for_relative_targets_and_keeps_every_other_id():
    smoke = load_config(CONFIGS / "smoke.toml")
    grid = with_section(smoke, "grid", targets=["absolute", "residual"])
    both = with_section(grid, "grid", contexts=["none", "lanes"])
    before, after = expand_grid(grid, "v1"), expand_grid(both, "v1")
    assert {r.run_id for r in before} <= {r.run_id for r in after}  # "none" ids are as they were
    lanes = [r for r in after if r.spec.context == "lanes"]
    assert len(after) == len(before) + len(lanes) > len(before)
    assert {r.spec.target for r in lanes} == {"residual"}  # absolute targets read no context
    assert all("-residual-lanes-" in r.run_id for r in lanes)


def test_two_or_more_seeds_add_one_ensemble_per_grid_point_and_keep_every_model_id():
    smoke = load_config(CONFIGS / "smoke.toml")
    seeded = with_section(smoke, "grid", seeds=[0, 1, 2])
    runs = expand_grid(seeded, "v1")
    models = [r for r in runs if r.kind == "model"]
    ensembles = [r for r in runs if r.kind == "ensemble"]
    assert len(models) == 60 and len(ensembles) == 20
    by_id = {r.run_id: r for r in models}
    for ensemble in ensembles:
        members = [by_id[m] for m in ensemble.members]
        assert [m.spec.seed for m in members] == [0, 1, 2] == list(ensemble.spec.seeds)
        assert {replace(m.spec, seed=0) for m in members} == {replace(ensemble.spec, seeds=None)}
        assert "-mean3-" in ensemble.run_id and ensemble.run_id not in by_id
    alone = with_section(seeded, "grid", seed_ensembles=False)
    assert [r.run_id for r in expand_grid(alone, "v1")] == [r.run_id for r in models]
    assert all(r.kind == "model" for r in expand_grid(smoke, "v1"))  # one seed: nothing to average


def test_the_plan_names_an_ensemble_by_its_seeds():
    seeded = with_section(load_config(CONFIGS / "smoke.toml"), "grid", seeds=[0, 1])
    runs = expand_grid(seeded, "v1")
    text = describe_plan(runs, set(), {r.run_id: "x" for r in runs})
    ensemble = next(line for line in text.splitlines() if "-mean2-" in line)
    assert " mean " in ensemble
    assert text.endswith(f"{len(runs)} runs, 0 done, {len(runs)} to train")
