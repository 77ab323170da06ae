"""Every file of tests/data has its source and licence in tests/data/SOURCES.md."""

import re

from conftest import TEST_DATA


def test_every_test_data_file_has_a_source_and_a_licence():
    sources = (TEST_DATA / "SOURCES.md").read_text()
    rows = {}
    folder = None
    for line in sources.splitlines():
        heading = re.fullmatch(r"## (\w+)/", line)
        if heading:
            folder = heading.group(1)
        elif folder and line.startswith("| ") and not line.startswith(("| file", "|---")):
            cells = [cell.strip() for cell in line.strip("|").split("|")]
            for name in cells[0].split(", "):
                rows[f"{folder}/{name}"] = cells[-1]
    files = {
        str(p.relative_to(TEST_DATA))
        for p in TEST_DATA.rglob("*")
        if p.is_file() and p.name != "SOURCES.md"
    }
    assert files, "tests/data is empty"
    assert files == set(rows), (sorted(files - set(rows)), sorted(set(rows) - files))
    assert all("GPL" in licence for licence in rows.values()), rows
