"""`dnekit compare`: the table of every trait with the tree, and bad input refused with one
line naming the problem and the taxa, no file written."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from dnekit.cli import main
from dnekit.study.compare import COLUMNS, PAIR_COLUMNS

TENK = Path(__file__).parent / "data" / "trees" / "10kTrees_Primates_v3_consensus.nex"
REAL = Path(__file__).parent / "data" / "phylo" / "real_traits.tsv"

ROWS = [
    ("Alouatta", "folivore", 300, 0.5),
    ("Alouatta", "folivore", 310, 0.52),
    ("Brachyteles", "folivore", 290, 0.49),
    ("Ateles", "frugivore", 200, 0.41),
    ("Saimiri", "frugivore", 180, 0.45),
    ("Callicebus", "frugivore", 210, 0.43),
    ("Chiropotes", "hard-object", 150, 0.38),
    ("Pithecia", "hard-object", 160, 0.36),
    ("Homo", "unknown", 1, 1),
    ("Notagenus", "folivore", 5, 5),
]


def table(tmp_path, rows=ROWS, header=("genus", "diet", "dne", "rfi")):
    path = tmp_path / "table.csv"
    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(header)
        writer.writerows(rows)
    return path


def compare(tmp_path, path, *more):
    out = tmp_path / "out.csv"
    code = main(["compare", str(path), "--tree", str(TENK), "--taxon", "genus", "--group",
                 "diet", "--output", str(out), *more])  # fmt: skip
    return code, out


def test_one_row_a_trait_with_every_method(tmp_path, capsys):
    pairs, record = tmp_path / "pairs.csv", tmp_path / "record.json"
    code, out = compare(tmp_path, table(tmp_path), "--contrasts", str(pairs), "--record",
                        str(record), "--permutations", "200", "--seed", "3")  # fmt: skip
    assert code == 0
    rows = list(csv.DictReader(open(out)))
    assert list(rows[0]) == list(COLUMNS) and [r["trait"] for r in rows] == ["dne", "rfi"]
    dne = rows[0]
    assert (dne["n_taxa"], dne["n_specimens"], dne["n_groups"]) == ("7", "8", "3")
    # Alouatta's two specimens are one taxon mean (305): the ANOVA of the seven means.
    from dnekit.study.phylo import one_way_anova

    means = np.array([305, 290, 200, 180, 210, 150, 160.0])
    groups = ["f", "f", "g", "g", "g", "h", "h"]
    assert float(dne["anova_f"]) == pytest.approx(one_way_anova(means, groups)[0], rel=1e-12)
    assert float(dne["pgls_bm_p"]) < 0.01 and 0 <= float(dne["lambda"]) <= 1
    shuffles_reaching_k = float(dne["blomberg_k_p"]) * 201  # (1 + reaching) / (1 + 200)
    assert shuffles_reaching_k == pytest.approx(round(shuffles_reaching_k))
    assert list(next(csv.DictReader(open(pairs)))) == list(PAIR_COLUMNS)
    saved = json.loads(record.read_text())
    assert saved["models"]["pgls_bm"].startswith("trait ~ group by GLS with the tree's Brownian")
    assert saved["phylogeny"]["missing"] == ["Notagenus"]
    assert saved["settings"]["seed"] == 3 and saved["settings"]["permutations"] == 200
    err = capsys.readouterr().err
    assert "1 taxa of" in err and "Notagenus" in err and "have no specimens (pruned)" in err
    again = tmp_path / "again.csv"
    main(["compare", str(table(tmp_path)), "--tree", str(TENK), "--taxon", "genus", "--group",
          "diet", "--output", str(again), "--permutations", "200", "--seed", "3"])  # fmt: skip
    assert again.read_bytes() == out.read_bytes()  # the seed decides every p-value
    # A trait's p-values are its own: the same with the other trait left out.
    alone = tmp_path / "alone.csv"
    main(["compare", str(table(tmp_path)), "--tree", str(TENK), "--taxon", "genus", "--group",
          "diet", "--output", str(alone), "--permutations", "200", "--seed", "3",
          "--traits", "rfi"])  # fmt: skip
    assert list(csv.DictReader(open(alone)))[0] == rows[1]


@pytest.mark.parametrize(
    "rows, more, message",
    [
        ([(g.lower() + "x", d, a, b) for g, d, a, b in ROWS], (),
         "no taxon of the table is a tip (or a genus of tips) of the tree"),
        ([r for r in ROWS if r[0] != "Brachyteles"] + [("Alouatta", "hard-object", 1, 1)], (),
         "taxa whose specimens are in different diet groups: Alouatta (folivore and hard-object)"),
        ([r if r[0] != "Ateles" else ("Ateles", "other", 1, 1) for r in ROWS], (),
         "diet groups with one taxon in the tree cannot be compared: other (Ateles)"),
        ([(g, d, a, 0.5) for g, d, a, _ in ROWS], ("--traits", "dne,rfi"),
         "traits with one value over every taxon: rfi"),
        ([r if r[0] != "Saimiri" else ("Saimiri", "frugivore", "nan", 1) for r in ROWS], (),
         "dne is missing (NaN) for taxa Saimiri"),
        (ROWS, ("--traits", "dne,orf"), "no trait column orf in the table"),
    ],
)  # fmt: skip
def test_bad_input_is_one_line_naming_it_and_writes_nothing(tmp_path, capsys, rows, more, message):
    code, out = compare(tmp_path, table(tmp_path, rows), *more)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and not out.exists()
    assert err[-1].startswith("dnekit: error: ") and message in err[-1], err


def test_by_default_a_column_of_one_value_is_left_out_and_said(tmp_path, capsys):
    code, out = compare(tmp_path, table(tmp_path, [(g, d, a, 0.5) for g, d, a, _ in ROWS]))
    assert code == 0
    assert [r["trait"] for r in csv.DictReader(open(out))] == ["dne"]
    assert "columns of one value, not compared: rfi" in capsys.readouterr().err


def test_a_missing_column_and_a_bad_tree_are_named(tmp_path, capsys):
    path = table(tmp_path, header=("genus", "food", "dne", "rfi"))
    code, out = compare(tmp_path, path)
    assert code == 1 and "the table has no column 'diet'" in capsys.readouterr().err
    bad = tmp_path / "bad.nwk"
    bad.write_text("((a:1,b:1;")
    out = tmp_path / "o.csv"
    code = main(["compare", str(table(tmp_path)), "--tree", str(bad), "--taxon", "genus",
                 "--group", "diet", "--output", str(out)])  # fmt: skip
    assert code == 1 and not out.exists()
    assert f"{bad}: not a readable Newick tree" in capsys.readouterr().err


def test_a_metrics_table_joined_to_its_sample_sheet(tmp_path):
    # The real teeth's values as `dnekit metrics` would write them, and a sheet naming them.
    lines = REAL.read_text().splitlines()[1:]
    sheet = tmp_path / "sheet.tsv"
    metrics = tmp_path / "metrics.csv"
    sheet_rows = ["specimen_id\tpath\tgenus\tdiet"]
    metric_rows = ["file,dne,rfi,opcr"]
    for k, line in enumerate(lines):
        taxon, group, dne, rfi, opcr = line.split("\t")
        diet = {"other": "frugivore"}.get(group, group)
        sheet_rows.append(f"s{k}\tmeshes/t{k}.ply\t{taxon.split('_')[0]}\t{diet}")
        metric_rows.append(f"/elsewhere/t{k}.ply,{dne},{rfi},{opcr}")
    sheet.write_text("\n".join(sheet_rows) + "\n")
    metrics.write_text("\n".join(metric_rows) + "\n")
    code, out = compare(tmp_path, metrics, "--sheet", str(sheet), "--permutations", "0")
    assert code == 0
    rows = list(csv.DictReader(open(out)))
    assert [r["trait"] for r in rows] == ["dne", "rfi", "opcr"]
    assert rows[0]["n_taxa"] == "6" and rows[0]["blomberg_k_p"] == "nan"


def test_a_column_with_no_value_is_no_trait():
    # `alpha_stop` (molaR's reason where its RFI stops) is empty where RFI has a value: a
    # table read back has it as a column of NaN, which is not compared by default
    import io

    import pandas as pd

    from dnekit.study.compare import numeric_traits

    table = pd.read_csv(io.StringIO("file,genus,diet,rfi,alpha_stop\na,A,x,0.5,\nb,B,y,0.6,\n"))
    assert pd.api.types.is_numeric_dtype(table["alpha_stop"])
    assert numeric_traits(table, {"genus", "diet"}) == ["rfi"]
