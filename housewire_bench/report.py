"""The benchmark report: a terminal table in the layout of the paper's Table 1,
JSON for machines, Markdown for papers and READMEs."""

from __future__ import annotations

import json
from pathlib import Path

from housewire_data.format.files import atomic_write_bytes

__all__ = ["COLUMNS", "UNITS", "markdown_table", "print_table", "write_json", "write_condition_json", "write_markdown"]

#: (group, distance, key) in the order of the paper's Table 1.
COLUMNS = [
    ("COV (%, ↑)", "CD", "COV-CD"), ("COV (%, ↑)", "EMD", "COV-EMD"),
    ("MMD (↓)", "CD ×10³", "MMD-CD"), ("MMD (↓)", "EMD ×10²", "MMD-EMD"),
    ("1-NN (%, ↓ to 50)", "CD", "1-NN-CD"), ("1-NN (%, ↓ to 50)", "EMD", "1-NN-EMD"),
    ("CVP (%, ↑)", "2L", "2L-CVP"), ("CVP (%, ↑)", "3L", "3L-CVP"),
    ("KLD (↓)", "comp.", "KLD"),
]
UNITS = {"COV-CD": "%", "COV-EMD": "%", "MMD-CD": "x1e3", "MMD-EMD": "x1e2", "1-NN-CD": "%", "1-NN-EMD": "%",
         "2L-CVP": "%", "3L-CVP": "%", "KLD": "nats"}


def _fmt(key: str, metrics: dict) -> str:
    v = metrics.get(key)
    if v is None:
        return "–"
    return f"{v:.3f}" if key == "KLD" else f"{v:.2f}"


def print_table(metrics: dict, title: str, notes: list[str], rows: list[tuple[str, dict]] = ()) -> None:
    """The metrics as a table in the layout of Table 1, and the notes under it, on stdout.

    A terminal gets them fitted to its width. A file or a pipe (a log) has no
    width to fit: it gets the whole table, no cell cut, and each note on one line.

    Parameters
    ----------
    metrics : dict
        Metric name (``COV-CD``, ..., the keys of :data:`COLUMNS`) to value; absent metrics get no column.
    title : str
    notes : list of str
    rows : list of (name, metrics), optional
        Further rows under ours (the paper's, :mod:`.published`), in our columns.
    """
    from rich.console import Console
    from rich.table import Table

    t = Table(title=title, show_lines=False)
    t.add_column("")
    for group, dist, key in COLUMNS:
        if key in metrics:
            t.add_column(f"{group}\n{dist}", justify="right")
    t.add_row("samples", *[_fmt(k, metrics) for _, _, k in COLUMNS if k in metrics])
    for name, row in rows:
        t.add_row(name, *[_fmt(k, row) for _, _, k in COLUMNS if k in metrics])
    console = Console()
    terminal = console.is_terminal
    if not terminal:
        # rich gives a file 80 columns and would cut the cells to fit ("samp…", "100.…")
        natural = console.measure(t, options=console.options.update_width(1 << 16)).maximum
        console = Console(width=max(console.width, natural))
    console.print(t)
    for n in notes:
        console.print(n, soft_wrap=not terminal)


def markdown_table(metrics: dict, name: str = "samples", rows: list[tuple[str, dict]] = ()) -> str:
    """The metrics as a Markdown table in the layout of Table 1: a header, one row named
    ``name``, and any further ``(name, metrics)`` rows in the same columns."""
    keys = [c for c in COLUMNS if c[2] in metrics]
    head = "| | " + " | ".join(f"{g} {d}" for g, d, _ in keys) + " |"
    sep = "|---|" + "---:|" * len(keys)
    lines = [head, sep] + [f"| {n} | " + " | ".join(_fmt(k, m) for _, _, k in keys) + " |"
                           for n, m in [(name, metrics), *rows]]
    return "\n".join(lines) + "\n"


def write_json(path: str | Path, metrics: dict, config: dict, invalid: list, info: dict, novelty: dict | None = None,
               extra: dict | None = None) -> None:
    """The report for machines: ``metrics`` with their ``units``, the ``config``, the
    ``invalid_samples`` left out, the ``exact_pairs`` per distance (``info``) and,
    where given, the ``novelty`` result and ``extra`` keys (the ``conventions``
    passport, ``per_shape``, ``published``)."""
    doc = {"metrics": metrics, "units": {k: UNITS[k] for k in metrics}, "config": config,
           "invalid_samples": invalid, "exact_pairs": info}
    if novelty is not None:
        doc["novelty"] = novelty
    doc.update(extra or {})
    atomic_write_bytes(path, (json.dumps(doc, indent=1) + "\n").encode())


def write_condition_json(path: str | Path, report) -> None:
    """The report of ``hwire bench --conditions`` alone: ``conditions`` (the
    accuracy, :class:`housewire_bench.conditions.ConditionReport`),
    ``condition_checks`` (per house) and the ``config`` (what was checked)."""
    doc = {**report.to_json(), "config": {"samples": report.path, "source": report.source,
                                          "n_samples": len(report.checks)}}
    atomic_write_bytes(path, (json.dumps(doc, indent=1) + "\n").encode())


def write_markdown(path: str | Path, metrics: dict, config: dict, name: str = "samples",
                   rows: list[tuple[str, dict]] = (), passport: str = "") -> None:
    """The Markdown table (with any further ``rows``), a sentence naming the settings and
    the distances' exact variants, and the conventions ``passport`` line."""
    text = markdown_table(metrics, name, rows)
    text += (f"\n{config['points']} points per house ({config['sampling']} sampling, seed {config['seed']}), "
             f"{config['normalize']} normalization; CD: {config['cd']}; EMD: {config['emd']}.\n")
    if passport:
        text += f"\n{passport}\n"
    atomic_write_bytes(path, text.encode())
