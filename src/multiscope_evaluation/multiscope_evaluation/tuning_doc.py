"""``docs/TUNING.md``: how each tuned default of the estimator was chosen, and every tuning run.

Rendered from ``docs/tuning_records.yaml`` (per setting: the record of its rule, seeds, runs and decision, as the
settings' docstrings carried it before) and the tuning scripts' results (``benchmarks/results/tuning.jsonl``,
``policy_tuning.jsonl``), with each setting's default read from the code. Every ``./multiscope benchmark`` run
rewrites it beside BENCHMARKS.md; ``python3 -m multiscope_evaluation.tuning_doc`` alone does too.
``tests/test_docs.py`` holds it to its sources and to every tuned setting of the code.
"""

from __future__ import annotations

import dataclasses
import re
import textwrap
from pathlib import Path
from typing import Any

import yaml

from multiscope_estimator.bench.provenance import read_stamped
from multiscope_estimator.core.policy.config import PolicyConfig
from multiscope_estimator.core.polish.config import RefineConfig

ROOT = Path(__file__).resolve().parents[3]
RECORDS = ROOT / "docs/tuning_records.yaml"
RESULTS = ROOT / "benchmarks/results"
CONFIGS: dict[str, Any] = {"RefineConfig": RefineConfig(), "PolicyConfig": PolicyConfig()}
RUN_FILES = ("tuning.jsonl", "policy_tuning.jsonl")
COMMIT = re.compile(r"\b[0-9a-f]{7}(?:-dirty)?\b")


def load_records(path: Path = RECORDS) -> list[dict[str, Any]]:
    """The records: a list of {setting, fields, decision, record}; ``ValueError`` where one is malformed."""
    records = yaml.safe_load(path.read_text(encoding="utf-8"))
    if not isinstance(records, list):
        raise ValueError(f"{path}: a list of records expected")
    for r in records:
        if not isinstance(r, dict) or not {"setting", "fields", "decision", "record"} <= set(r):
            raise ValueError(f"{path}: each record needs setting, fields, decision and record: {r!r}")
    return records


def tuned_fields(cls_name: str) -> list[str]:
    """The fields a config class's docstring or comments mark ``(tuned)``: each must have a record."""
    source = Path(type(CONFIGS[cls_name]).__module__.replace(".", "/") + ".py")
    text = (ROOT / "src/multiscope_estimator" / source).read_text(encoding="utf-8")
    names = [f.name for f in dataclasses.fields(CONFIGS[cls_name])]
    found = []
    if cls_name == "RefineConfig":  # docstring attributes "a / b: ... (tuned)."
        for m in re.finditer(r"^        ([a-z_ /]+): (.*?)(?=^        [a-z_ /]+: |^\s*$)", text, re.M | re.S):
            if "(tuned)" in m.group(2):
                found.append(m.group(1).split(" / ")[0].strip())
    else:  # a comment block ending "(tuned)" above its field
        lines = text.splitlines()
        for i, line in enumerate(lines):
            if line.strip().startswith("#") and line.rstrip().endswith("(tuned)"):
                nxt = next(j for j in range(i + 1, len(lines)) if not lines[j].strip().startswith("#"))
                field = re.match(r"^    ([a-z_]+):", lines[nxt])
                if field:
                    found.append(field.group(1))
    return [f for f in found if f in names]


def _runs(results: Path) -> dict[str, list[dict[str, Any]]]:
    return {name: read_stamped(results / name) for name in RUN_FILES}


def _anchor(file: str, index: int, commit: str) -> str:
    return f"{file.split('.', maxsplit=1)[0].replace('_', '-')}-{index + 1}-{commit}"


def settings_section(records: list[dict[str, Any]], runs: dict[str, list[dict[str, Any]]]) -> list[str]:
    """The per-setting records, each with its fields' current defaults and links to the runs it names."""
    by_commit: dict[str, list[tuple[str, int, str]]] = {}
    for file, file_runs in runs.items():
        for i, run in enumerate(file_runs):
            commit = str(run.get("commit", ""))
            by_commit.setdefault(commit.removesuffix("-dirty"), []).append((file, i, commit))
    lines = ["## Settings", "", "| setting | default | decision |", "|---|---|---|"]
    for r in records:
        cls_name = r["setting"].split(".")[0].split(" ")[0]
        config = CONFIGS.get(cls_name)
        defaults = ", ".join(f"`{f} = {getattr(config, f)!r}`" for f in r["fields"] if hasattr(config, f))
        lines.append(f"| [{r['setting']}](#{_slug(r['setting'])}) | {defaults or '-'} | {r['decision']} |")
    lines.append("")
    for r in records:
        named = []
        for c in dict.fromkeys(m.removesuffix("-dirty") for m in COMMIT.findall(r["record"])):
            named += [f"[{f} run {i + 1}](#{_anchor(f, i, commit)})" for f, i, commit in by_commit.get(c, [])]
        lines += [f"### {r['setting']}", ""]
        if r["fields"]:
            fields = ", ".join(f"`{f}`" for f in r["fields"])
            lines += [
                f"Fields: {fields}. Decision: {r['decision']}.",
                "",
            ]
        lines += [*textwrap.wrap(r["record"], 116), ""]
        if named:
            lines += ["Runs it names: " + ", ".join(named) + ".", ""]
    return lines


def _slug(heading: str) -> str:
    """GitHub's anchor of a markdown heading."""
    return re.sub(r"[^a-z0-9 _-]", "", heading.lower()).replace(" ", "-")


def runs_section(runs: dict[str, list[dict[str, Any]]]) -> list[str]:
    """Every tuning run, oldest first per script: the filter's (``tune.py``) and the next-poke policy's."""
    from multiscope_evaluation.policies import policy_tuning_section  # noqa: PLC0415
    from multiscope_evaluation.report import filter_tuning_section  # noqa: PLC0415

    lines = filter_tuning_section(runs["tuning.jsonl"], lambda i, c: _anchor("tuning.jsonl", i, c))
    lines += policy_tuning_section(runs["policy_tuning.jsonl"], lambda i, c: _anchor("policy_tuning.jsonl", i, c))
    return lines


def render(records_path: Path = RECORDS, results: Path = RESULTS) -> str:
    """The text of ``docs/TUNING.md``."""
    records = load_records(records_path)
    runs = _runs(results)
    lines = [
        "# Tuning",
        "",
        "Generated from `docs/tuning_records.yaml` and `benchmarks/results/{tuning,policy_tuning}.jsonl` by",
        "`python3 -m multiscope_evaluation.tuning_doc` (and every `./multiscope benchmark` run); do not edit by hand.",
        "How each tuned default of the estimator was chosen: the rule (written before the run where the record says",
        "so), the simulated seeds (>= 1000 only; the benchmark's seeds 0-9 are never tuned on), the runs and the",
        "decision; the defaults are read from the code. Then every tuning run, oldest first.",
        "",
        *settings_section(records, runs),
        *runs_section(runs),
    ]
    return "\n".join(lines).rstrip() + "\n"


def write_tuning_md(out: Path = ROOT / "docs/TUNING.md", results: Path = RESULTS) -> Path:
    """Write ``out``; returns it."""
    out.write_text(render(RECORDS, results), encoding="utf-8")
    return out


if __name__ == "__main__":
    print(f"wrote {write_tuning_md()}")
