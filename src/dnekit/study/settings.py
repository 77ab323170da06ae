"""The study's settings checked against their schema, every problem at once.

Snakemake's own `validate` stops at the first problem and calls every file "config file";
`check_settings` lists each problem with where it is (``experiments.noise.replicates: -1 is
less than the minimum of 1``) and names what was checked. The workflow calls it before
Snakemake's `validate`, which then only fills in the defaults.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ParameterError


def schema_problems(data, schema_file) -> list[str]:
    """Every way `data` breaks the JSON schema in `schema_file` (YAML), in document order.

    Examples
    --------
    >>> import tempfile, os
    >>> schema = os.path.join(tempfile.mkdtemp(), "s.yaml")
    >>> _ = open(schema, "w").write("type: object\\nproperties:\\n  n: {type: integer, "
    ...                             "minimum: 1}\\n  name: {type: string}\\n")
    >>> schema_problems({"n": 0, "name": 3}, schema)
    ['n: 0 is less than the minimum of 1', "name: 3 is not of type 'string'"]
    """
    import jsonschema
    import yaml

    schema = yaml.safe_load(Path(schema_file).read_text())
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(data), key=lambda e: [str(p) for p in e.absolute_path])
    return [
        f"{'.'.join(str(p) for p in e.absolute_path) or '(top level)'}: {e.message}" for e in errors
    ]


def check_settings(data, schema_file, source: str) -> None:
    """Raise one error that lists every problem of `data` (read from `source`)."""
    problems = schema_problems(data, schema_file)
    if problems:
        count = f"{len(problems)} problem{'s' if len(problems) > 1 else ''}"
        raise ParameterError(f"{source}: {count}: " + "; ".join(problems))
