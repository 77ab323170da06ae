"""config/paper_values.yaml holds every number of the paper's Tables 1-3, as transcribed in
tests/data/paper/shan2019_tables.tsv."""

import csv
from decimal import Decimal
from pathlib import Path

import yaml

from conftest import TEST_DATA

ROOT = Path(__file__).resolve().parents[1]
TABLE2_COLUMNS = {
    "avizo_100_iterations": "avizo_standin_over_raw",
    "hc_laplacian_3_iterations": "hc_laplacian_over_raw",
    "implicit_fairing_3_iterations": "implicit_fairing_over_raw",
    "cov_of_the_three_smoothed": "cov_smoothed",
}


def our_name(name: str) -> str:
    """'ariadne eps=0.10' -> 'ariadne_0.1' (our metric labels); others unchanged."""
    if name.startswith("ariadne eps="):
        return f"ariadne_{float(name.split('=')[1]):g}"
    return name


def test_every_printed_cell_is_in_the_config_with_its_printed_value():
    tables = TEST_DATA / "paper" / "shan2019_tables.tsv"
    published = yaml.safe_load((ROOT / "config" / "paper_values.yaml").read_text())
    with open(tables, newline="") as stream:
        rows = list(csv.DictReader(stream, delimiter="\t"))
    checked = 0
    for row in rows:
        if row["table"] == "table1_mean_cv":
            cell = published["table1"][our_name(row["row"])][f"{row['column']}_teeth"]
        elif row["table"] == "table2_smoothing":
            if row["column"] == "raw":  # printed as 1: ours is the raw value itself
                continue
            genus, metric = row["row"].split(" ", 1)
            cell = published["table2"][f"{genus} {our_name(metric)}"][TABLE2_COLUMNS[row["column"]]]
        else:
            cell = published["table3"][row["row"]][our_name(row["column"])]
        assert Decimal(str(cell)) == Decimal(row["value"]), row
        checked += 1
    assert checked == 15 + 7 * 2 * 4 + 6 * 8
    # Every null is a cell the paper does not print, and the config says why.
    nulls = [
        (table, r, c)
        for table in ("table1", "table2", "table3")
        for r, columns in published[table].items()
        for c, v in columns.items()
        if v is None
    ]
    assert nulls and all("sin_surface" in c for _, _, c in nulls)
    assert any("sin_surface" in item["cells"] for item in published["not_printed"])
