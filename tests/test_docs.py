"""The documentation's shape: generated files match their sources, the settings' docstrings are short, the README
fits a newcomer's ten minutes, and every tuned setting of the code has its record.
"""

from __future__ import annotations

import ast
from pathlib import Path

from multiscope_evaluation.tuning_doc import load_records, render, tuned_fields

ROOT = Path(__file__).resolve().parents[1]
CORE = ROOT / "src/multiscope_estimator/multiscope_estimator/core"


def _class_text_lines(path: Path, name: str) -> int:
    """Lines of a class's docstring and of the comments in its body before its first method."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    cls = next(n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == name)
    doc = ast.get_docstring(cls) or ""
    first_method = next((n.lineno for n in cls.body if isinstance(n, ast.FunctionDef)), cls.end_lineno or 0)
    body = path.read_text(encoding="utf-8").splitlines()[cls.lineno : first_method - 1]
    return len(doc.splitlines()) + sum(line.strip().startswith("#") for line in body)


def test_the_settings_docstrings_say_what_a_setting_is_not_its_history() -> None:
    assert _class_text_lines(CORE / "polish/config.py", "RefineConfig") < 80
    assert _class_text_lines(CORE / "policy/config.py", "PolicyConfig") < 80


def test_tuning_md_is_generated_from_its_sources() -> None:
    assert (ROOT / "docs/TUNING.md").read_text(encoding="utf-8") == render(), (
        "docs/TUNING.md is stale: run `python3 -m multiscope_evaluation.tuning_doc`"
    )


def test_every_tuned_setting_has_its_record_and_every_record_a_setting() -> None:
    records = load_records()
    covered = {(r["setting"].split(".")[0], f) for r in records for f in r["fields"]}
    for cls_name in ("RefineConfig", "PolicyConfig"):
        tuned = tuned_fields(cls_name)
        assert len(tuned) >= 10, (cls_name, tuned)  # the parser reads the marks (a silent parser would pass)
        missing = [f for f in tuned if (cls_name, f) not in covered]
        assert not missing, f"{cls_name}: (tuned) without a record in docs/tuning_records.yaml: {missing}"
    for r in records:
        assert len(r["record"]) > 80, r["setting"]


def test_readme_fits_a_newcomer() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8").splitlines()
    assert len(readme) < 200, len(readme)
    assert (ROOT / "docs/DESIGN.md").is_file()


def test_benchmarks_md_opens_with_its_targets() -> None:
    text = (ROOT / "BENCHMARKS.md").read_text(encoding="utf-8")
    head = text[: text.index("## Accuracy")]
    assert "## Targets" in head and "| benchmark | figure | target | met | commit |" in head, head[:500]
