"""The result of a sweep: the table of variants, the best ones, the Pareto front, maps, and the files."""

from __future__ import annotations

import io
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from serialdyn.studies import analysis
from serialdyn.studies.study import Goal, Study, variable_unit
from serialdyn.studies.variant import Context, Metric, build, reduce, seam_overrides


@dataclass(frozen=True)
class SweepResult:
    """Every variant of a study, one row each.

    Attributes
    ----------
    study : Study
    context : Context
        The robot, seam file and settings the rows were computed from.
    table : pyarrow.Table
        One row per variant, sorted by ``variant`` (the id in the design): the variables, ``reachable``,
        ``failure`` (why the seam could not be followed, empty when it could), ``samples`` and the
        metrics (units in :attr:`metrics`; NaN for a variant that is not reachable).
    metrics : dict of str to Metric
    computed : ndarray of int64, shape (C,)
        Ids of the variants computed by this run.
    stored : ndarray of int64, shape (S,)
        Ids read from an earlier, resumed run.
    task_seconds : ndarray, shape (T,)
        Time each task (batch of variants) took on its worker, s.
    workers : int
        Dask workers (threads) that ran the tasks; 0 when run in this process.
    elapsed : float
        Wall time of the sweep, s.
    fingerprint : str
        What the rows were computed from (see :func:`serialdyn.studies.run.fingerprint`).

    Examples
    --------
    >>> from serialdyn.studies import parse_study
    >>> study = parse_study('title = "weave frequency"\\n[variables]\\nweave.frequency = [0.5, 1.0]\\n'
    ...                     '[weld]\\nsample_rate = 10\\n[objectives]\\npeak.m32 = "min"\\n')
    >>> from serialdyn.studies import sweep
    >>> result = sweep("ttr", "ttr_line", study, workers=0)
    >>> result.columns["peak.m32"].round(4)  # N m, one row per variant
    array([0.0419, 0.0352])
    >>> row = result.best_row()
    >>> result.values(row), result.workers
    ({'weave.frequency': 1.0}, 0)
    """

    study: Study
    context: Context
    table: Any
    metrics: dict[str, Metric]
    computed: np.ndarray
    stored: np.ndarray
    task_seconds: np.ndarray
    workers: int
    elapsed: float
    fingerprint: str

    # -- the table ----------------------------------------------------------------------------------
    @property
    def columns(self) -> dict[str, np.ndarray]:
        """The table's columns as NumPy arrays, shape (V,) each."""
        return analysis.columns(self.table)

    @property
    def variants(self) -> int:
        return self.table.num_rows

    @property
    def feasible(self) -> np.ndarray:
        """Rows that follow the whole seam and meet every constraint, shape (V,) bool."""
        return analysis.feasible(self.columns, self.study)

    def best(self) -> dict[str, int | None]:
        """For each objective, the row of its best feasible variant (None when no variant is feasible)."""
        return analysis.best(self.columns, self.study)

    def values(self, row: int) -> dict[str, Any]:
        """The variables of the variant in ``row``."""
        cols = self.columns
        return {name: _plain(cols[name][row]) for name in self.study.names}

    def pareto(self) -> np.ndarray:
        """Rows of the Pareto front of the study's two chosen objectives (empty without two)."""
        if len(self.study.pareto) != 2:
            return np.zeros(0, dtype=np.int64)
        cols = self.columns
        goals = tuple(self._goal(m) for m in self.study.pareto)
        a, b = self.study.pareto
        return analysis.pareto_front(cols[a].astype(float), cols[b].astype(float), goals, self.feasible)

    def maps(self) -> list[analysis.Map]:
        """The study's map metrics over its two map variables, among feasible variants ("reached" among
        all)."""
        if len(self.study.map) != 2:
            return []
        cols, ok = self.columns, self.feasible
        gridded = self.study.design.value == "grid"
        out = []
        for m in self.study.map_metrics:
            mask = np.ones_like(ok) if m == "reached" else ok
            better = "max" if self._goal(m) is Goal.MAX else "min"
            out.append(analysis.metric_map(cols, *self.study.map, m, better, mask, gridded))
        return out

    def _goal(self, metric: str) -> Goal:
        for o in self.study.objectives:
            if o.metric == metric:
                return o.goal
        return Goal(self.metrics[metric].better)

    # -- the best variant's weld --------------------------------------------------------------------
    def best_row(self) -> int | None:
        """Row of the best feasible variant of the first objective (None without objective or feasible
        variant)."""
        if not self.study.objectives:
            return None
        return self.best()[self.study.objectives[0].metric]

    def exported(self, row: int) -> dict[str, str]:
        """The variant as files ``serialdyn weld`` reads: ``robot.toml`` (its robot: placement, masses and
        payload folded in) and ``seam.toml`` (the seam file with the study's values and tracked point)."""
        from serialdyn.studies.export import robot_toml, seam_toml

        values = self.values(row)
        robot, spec, point = build(self.context, values)
        tool = {}
        if point is not None:
            tool["point"] = point
        if spec.tool.initial is not None:
            tool["initial"] = list(spec.tool.initial)
        return {"robot.toml": robot_toml(robot),
                "seam.toml": seam_toml(self.context.seam_text, seam_overrides(self.study, values), tool)}

    def weld_command(self, folder: str | Path = "best") -> str:
        """The ``serialdyn weld`` command that solves the exported variant in ``folder``."""
        folder = Path(folder)
        extra = ""
        if self.study.weld.ik != "auto":
            extra += f" --ik {self.study.weld.ik}"
        if self.study.weld.method != "virtual-powers":
            extra += f" --method {self.study.weld.method}"
        return f"serialdyn weld {folder / 'robot.toml'} --seam {folder / 'seam.toml'}{extra} --out {folder / 'weld'}"

    def weld(self, row: int):
        """The weld of one variant, solved by the weld pipeline from its exported files (:meth:`exported`),
        as ``serialdyn weld`` solves it."""
        from serialdyn.io._toml import parse_toml
        from serialdyn.io.native import load_native
        from serialdyn.motion.seamfile import parse_weld
        from serialdyn.weld import weld

        files = self.exported(row)
        robot = load_native("robot.toml", parse_toml(files["robot.toml"], "robot.toml"))
        spec = parse_weld(files["seam.toml"], "seam.toml")
        return weld(robot, spec, ik=self.study.weld.ik, method=self.study.weld.method)

    def confirm(self, row: int, run=None) -> bool:
        """Whether the weld of the variant's exported files (``run``, or :meth:`weld`) gives its stored row,
        bit for bit."""
        fresh = reduce(run if run is not None else self.weld(row), self.metrics)
        cols = self.columns
        return all(_same(v, _plain(cols[k][row])) for k, v in fresh.items())

    # -- presentation --------------------------------------------------------------------------------
    def __repr__(self) -> str:
        cols = self.columns
        reach = int(cols["reachable"].sum())
        text = (f"SweepResult({self.study.title or self.study.source!r}: {self.variants} variants, {reach} reachable, "
                f"{int(self.feasible.sum())} feasible")
        row = self.best_row()
        if row is not None:
            m = self.study.objectives[0].metric
            text += (f"; best {m} = {float(cols[m][row]):.4g}{_unit(self.metrics[m].unit)} "
                     f"at variant {int(cols['variant'][row])}")
        return text + ")"

    def _repr_markdown_(self) -> str:
        return self.summary_markdown(with_files=False)

    def summary_markdown(self, with_files: bool = True, confirmed: bool | None = None) -> str:
        s, cols, ok = self.study, self.columns, self.feasible
        reach = cols["reachable"].astype(bool)
        lines = [f"# Sweep{': ' + s.title if s.title else ''}", "",
                 f"- Robot: `{self.context.robot.name}`; seam file: `{self.context.seam_source}`; study file: "
                 f"`{s.source}`",
                 f"- Design: {s.design.value}" + (f", {s.samples} samples, seed {s.seed}" if s.samples else "")
                 + f"; variables: {', '.join(f'{v.name} [{variable_unit(v.name)}]' for v in s.variables)}",
                 f"- Variants: {self.variants}; reachable {int(reach.sum())}; feasible {int(ok.sum())}"
                 + (f" (constraints: {'; '.join(c.describe() for c in s.constraints)})" if s.constraints else ""),
                 f"- Computed in this run: {self.computed.size}; taken from an earlier run: {self.stored.size}; "
                 f"{self.workers or 'no'} Dask workers; {self.elapsed:.3g} s"
                 + (f"; tasks of {np.median(self.task_seconds):.3g} s (median)" if self.task_seconds.size else ""),
                 ""]
        failures = {}
        for f in cols["failure"][~reach]:
            failures[f] = failures.get(f, 0) + 1
        if failures:
            lines += ["Not reachable: " + ", ".join(f"{n} ({why})" for why, n in sorted(failures.items())), ""]
        best = self.best()
        if s.objectives:
            metric_names = [o.metric for o in s.objectives]
            lines += ["## Best variants", "",
                      "| objective | variant | " + " | ".join(s.names) + " | "
                      + " | ".join(f"{m}{_unit(self.metrics[m].unit, '[]')}" for m in metric_names) + " |",
                      "|" + "---|" * (2 + len(s.names) + len(metric_names))]
            for o in s.objectives:
                row = best[o.metric]
                if row is None:
                    lines.append(f"| {o.goal.value} {o.metric} | no feasible variant |" + " |" * (
                        len(s.names) + len(metric_names)))
                    continue
                lines.append(f"| {o.goal.value} {o.metric} | {int(cols['variant'][row])} | "
                             + " | ".join(_fmt(cols[n][row]) for n in s.names) + " | "
                             + " | ".join(_fmt(cols[m][row]) for m in metric_names) + " |")
            lines.append("")
        front = self.pareto()
        if front.size:
            a, b = s.pareto
            lines += [f"## Pareto front of {a} and {b}", "",
                      f"{front.size} variants: " + ", ".join(
                          f"{int(cols['variant'][r])} ({_fmt(cols[a][r])}, {_fmt(cols[b][r])})" for r in front), ""]
        if confirmed is not None:
            row = self.best_row()
            lines += ["## The best variant's weld", "",
                      f"Variant {int(cols['variant'][row])} is exported as `best/robot.toml` (its robot, with the "
                      "placement, masses and payload folded in) and `best/seam.toml` (the seam file with the "
                      "study's values). Solved again from them by the weld pipeline, it "
                      + ("gives its row of the table bit for bit" if confirmed else "DIFFERS from its row")
                      + "; its tables, figures and summary are in `best/`. The same by the command:", "",
                      f"    {self.weld_command()}", ""]
        if with_files:
            lines += ["## Files", "",
                      "- `results.parquet`, `results.csv`: one row per variant (units in the CSV header)",
                      "- `variants/`: the Parquet dataset the sweep streamed its batches into (for `--resume`)",
                      "- `best.csv`: the best feasible variant of each objective",
                      "- `pareto.png`, `map.png` (and SVG): the Pareto front and the maps, where the study has them",
                      "- `best/`: the weld of the best variant of the first objective", ""]
        return "\n".join(lines)

    def plot(self) -> dict[str, Any]:
        """The study's figures (``matplotlib.figure.Figure``) by name: ``pareto`` where the study has two
        objectives, ``map`` where it has two numeric variables (:mod:`serialdyn.figures.sweep`)."""
        from serialdyn.figures import sweep_figures

        return {name: job() for name, job in sweep_figures(self).items()}

    # -- files -------------------------------------------------------------------------------------
    def files(self, weld_figures: bool = True) -> tuple[dict[str, bytes], dict[str, bytes]]:
        """The output files in memory: those of the folder, and those of its ``best/`` folder."""
        import pyarrow.csv as pacsv
        import pyarrow.parquet as pq

        from serialdyn.figures import figure_bytes

        buf = io.BytesIO()
        pq.write_table(self.table, buf)
        units = {m: x.unit for m, x in self.metrics.items()} | {n: variable_unit(n) for n in self.study.names}
        csv_table = self.table.rename_columns([f"{c} [{units[c]}]" if units.get(c, "1") not in ("1", "")
                                               else c for c in self.table.column_names])
        csv = io.BytesIO()
        pacsv.write_csv(csv_table, csv)
        files = {"results.parquet": buf.getvalue(), "results.csv": csv.getvalue(), "best.csv": self._best_csv()}
        for name, fig in self.plot().items():
            for fmt in ("png", "svg"):
                files[f"{name}.{fmt}"] = figure_bytes(fig, fmt)
        best_files: dict[str, bytes] = {}
        row = self.best_row()
        confirmed = None
        if row is not None:
            run = self.weld(row)
            confirmed = self.confirm(row, run)
            best_files = {name: text.encode() for name, text in self.exported(row).items()}
            best_files.update(run.files(weld_figures))
            best_files["variant.json"] = json.dumps(
                {"variant": int(self.columns["variant"][row]), "values": self.values(row),
                 "row_confirmed": confirmed}, indent=1).encode()
        files["summary.md"] = self.summary_markdown(confirmed=confirmed).encode()
        return files, best_files

    def write(self, out: str | Path, weld_figures: bool = True) -> list[Path]:
        """Write the files into ``out`` (beside the streamed ``variants/`` dataset) and the best variant's
        weld into ``out/best``, each folder all at once."""
        from serialdyn.io.output import write_folder

        files, best_files = self.files(weld_figures)
        written = write_folder(Path(out), files, keep=("variants",))
        if best_files:
            written += write_folder(Path(out) / "best", best_files)
        return written

    def _best_csv(self) -> bytes:
        cols, s = self.columns, self.study
        names = ["objective", "goal", "variant", *s.names, *self.metrics]
        lines = [",".join(names)]
        for o in s.objectives:
            row = self.best()[o.metric]
            if row is None:
                continue
            vals = [o.metric, o.goal.value, str(int(cols["variant"][row]))]
            vals += [_csv(cols[n][row]) for n in (*s.names, *self.metrics)]
            lines.append(",".join(vals))
        return ("\n".join(lines) + "\n").encode()


def _unit(unit: str, brackets: str = "") -> str:
    """`` unit`` (or `` [unit]``) to follow a value or a name; nothing for a ratio."""
    if unit in ("", "1"):
        return ""
    return f" {brackets[:1]}{unit}{brackets[1:]}"


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (np.isnan(a) and np.isnan(b))
    return a == b


def _plain(x):
    if isinstance(x, np.generic):
        return x.item()
    return x


def _fmt(x) -> str:
    x = _plain(x)
    return f"{x:.6g}" if isinstance(x, float) else str(x)


def _csv(x) -> str:
    x = _plain(x)
    return repr(x) if isinstance(x, float) else str(x)
