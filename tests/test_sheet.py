"""The sample sheet: every problem at once, line by line, before any job runs."""

import pytest

from dnekit.study.sheet import SampleSheetError, read_sample_sheet

HEADER = "specimen_id\tpath\tgenus\tdiet\tsource\tnotes\n"


def sheet(tmp_path, body, header=HEADER, encoding="utf-8"):
    (tmp_path / "m.ply").write_text("ply")
    path = tmp_path / "s.tsv"
    path.write_bytes((header + body).replace("MESH", str(tmp_path / "m.ply")).encode(encoding))
    return path


def problems(path):
    with pytest.raises(SampleSheetError) as caught:
        read_sample_sheet(path)
    return str(caught.value)


def test_a_good_sheet_and_its_defaults(tmp_path):
    table = read_sample_sheet(
        sheet(tmp_path, "t1\tMESH\tAteles\t\t\t\r\n\nt2\tMESH\tAlouatta\tfolivore\tmuseum\tcast\n")
    )
    assert table.specimen_id.tolist() == ["t1", "t2"]  # a CRLF line and a blank one
    assert table.diet.tolist() == ["unknown", "folivore"]
    assert table.source.tolist() == ["real", "museum"] and table.notes.tolist() == ["", "cast"]
    # Only a header: no specimens, no error.
    assert len(read_sample_sheet(sheet(tmp_path, ""))) == 0


def test_every_problem_is_reported_with_its_line(tmp_path):
    found = problems(
        sheet(
            tmp_path,
            ".\tMESH\tAteles\tfrugivore\t\t\n"
            "..\tMESH\tAteles\tfrugivore\t\t\n"
            "Tooth\tMESH\tAteles\tfrugivore\t\t\n"
            "tooth\tMESH\tAteles\tfrugivore\t\t\n"
            "x\tMESH\t</script><img src=x onerror=alert(1)>\tfolivore\t\t\n"
            "y\tMESH\tAlou|atta\tfolivore\t\t\n"
            "z\tMESH\t$\\frac$\tfolivore\t\t\n"
            "w\tMESH\tAteles\tfolivore\t\t" + "n" * 201 + "\n"
            "v\tMESH\tAteles\tfolivore\t\t\textra\n"
            "u\tnowhere.ply\tAteles\tseeds\t\t\n",
        )
    )
    assert found.startswith(str(tmp_path / "s.tsv") + ": invalid sample sheet:")
    for expected in (
        "line 2 (.): specimen_id '.' is not a safe file name",
        "line 3 (..): specimen_id '..' is not a safe file name",
        "line 5 (tooth): duplicate specimen_id tooth (as Tooth, but for case)",
        "line 6 (x): genus '</script><img src=x onerror=alert(1)>' holds",
        "line 7 (y): genus 'Alou|atta' holds",
        "line 8 (z): genus '$\\\\frac$'",
        "line 9 (w): notes is longer than 200 characters",
        "line 10: 7 fields where the header has 6",
        "line 11 (u): no such file nowhere.ply",
        "line 11 (u): unknown diet 'seeds'",
    ):
        assert expected in found, expected


def test_sheets_that_cannot_be_read_are_one_clear_error(tmp_path):
    assert "missing column diet" in problems(sheet(tmp_path, "", "specimen_id\tpath\tgenus\n"))
    latin = sheet(tmp_path, "t\tMESH\tAtel\xe8s\tfolivore\t\t\n", encoding="latin-1")
    assert "is not UTF-8 (byte 0xe8 at offset" in problems(latin)
    assert "not a regular file" in problems("/dev/zero")
    assert "not a regular file" in problems(tmp_path)
    assert "no such sample sheet" in problems(tmp_path / "none.tsv")


def test_a_non_orientable_surface_is_never_offered_a_repair(tmp_path):
    """A Möbius strip cannot be oriented: the study stops on it even with prepare.repair,
    where a surface whose winding only disagrees is repaired."""
    import damaged
    from dnekit.inspection.check import check_file
    from dnekit.mesh.formats import save_ply
    from dnekit.study.sheet_check import specimen_problems

    save_ply(tmp_path / "mobius.ply", damaged.mobius())
    strip = check_file(tmp_path / "mobius.ply")
    assert strip["orientable"] == 0 and strip["measurable"] == 0
    for repair in (False, True):
        assert specimen_problems(strip, {}, repair=repair) == [strip["problem"]]
    flipped = {**strip, "orientable": 1, "problem": "faces wound both ways"}
    assert specimen_problems(flipped, {}, repair=True) == []
    assert specimen_problems(flipped, {}, repair=False) == [
        "faces wound both ways (or set prepare.repair: true to repair it within the study)"
    ]
    unread = {"measurable": 0, "problem": "not a PLY file", "orientable": "", "vertices": ""}
    assert specimen_problems(unread, {}, repair=True) == ["not a PLY file"]


def test_a_second_surface_is_read_where_the_sheet_has_one(tmp_path):
    oes, edj = tmp_path / "oes.ply", tmp_path / "edj.ply"
    oes.write_text("ply")
    edj.write_text("ply")
    plain = tmp_path / "plain.tsv"
    plain.write_text(f"specimen_id\tpath\tgenus\tdiet\nm1\t{oes}\tPongo\t\n")
    assert "edj_path" not in read_sample_sheet(plain).columns  # the tables stay as they were
    paired = tmp_path / "paired.tsv"
    paired.write_text(
        f"specimen_id\tpath\tgenus\tdiet\tedj_path\nm1\t{oes}\tPongo\t\t{edj}\nm2\t{oes}\tPongo\t\t\n"
    )
    assert read_sample_sheet(paired).edj_path.tolist() == [str(edj), ""]
    paired.write_text(
        f"specimen_id\tpath\tgenus\tdiet\tedj_path\n"
        f"m1\t{oes}\tPongo\t\t{tmp_path / 'gone.ply'}\nm2\t{oes}\tPongo\t\t{oes}\n"
    )
    with pytest.raises(SampleSheetError) as raised:
        read_sample_sheet(paired)
    assert f"line 2 (m1): no such file {tmp_path / 'gone.ply'} (edj_path)" in str(raised.value)
    assert "line 3 (m2): edj_path is the path itself" in str(raised.value)
