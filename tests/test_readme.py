"""The README's job-file reference lists exactly the keys the validator knows."""

import re
from pathlib import Path

from fswgen.job import SCHEMA, schema_markdown

README = (Path(__file__).resolve().parent.parent / "README.md").read_text()


def test_job_reference_table_is_current():
    block = README.split("<!-- job-schema:begin")[1].split("-->", 1)[1].split("<!-- job-schema:end -->")[0]
    assert block.strip() == schema_markdown().strip()


def test_every_schema_key_is_documented_in_the_readme():
    keys = set(re.findall(r"\| `([a-z_]+\.[A-Za-z0-9_]+)` \|", README))
    assert keys == {f"{s}.{k}" for s, fields in SCHEMA.items() for k in fields}
