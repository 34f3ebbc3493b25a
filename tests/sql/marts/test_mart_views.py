"""The version's marts over its Parquet files: views, also in a warehouse that stored a table."""

import polars as pl

from tasks import warehouse


def test_fct_windows_is_a_view_even_where_an_older_build_stored_a_table(con, tmp_path):
    con.execute("set file_search_path = $p", {"p": str(tmp_path)})
    pl.DataFrame({"window_id": [0, 1], "split": ["train", "test"]}).write_parquet(
        tmp_path / "windows.parquet"
    )
    con.sql("select 7 as window_id").create("fct_windows")  # a table, as earlier builds left it
    warehouse.build(con, "fct_windows", {"windows_file": "windows.parquet"})
    kinds = con.execute(
        "select table_type from information_schema.tables where table_name = 'fct_windows'"
    )
    assert kinds.fetchall() == [("VIEW",)]
    assert con.execute("select list(window_id order by 1) from fct_windows").fetchone() == ([0, 1],)
