"""Which run `predict --run` means: a run id, or `best`, and one clear line when there is none."""

import duckdb
import pytest

from tasks import warehouse
from tasks.predict.predict import resolve_run


def test_no_runs_yet_says_to_train_first():
    with pytest.raises(warehouse.StageError, match="run `vessel-pinn train` first"):
        resolve_run(duckdb.connect(), "lstm-basic-x")


def test_a_run_id_is_its_row_and_an_unknown_one_names_how_to_list_them():
    con = duckdb.connect()
    con.sql("select 'b-cv' as run_id, 'baseline' as kind, 410.0 as val_ade_m").create("stg_runs")
    assert resolve_run(con, "b-cv") == {"run_id": "b-cv", "kind": "baseline", "val_ade_m": 410.0}
    with pytest.raises(warehouse.StageError, match="no completed run 'b-ctra'; list them with"):
        resolve_run(con, "b-ctra")
