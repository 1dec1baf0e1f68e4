"""Entry point: ``python -m benchmarks.run [--quick] [--out DIR]``.

Prints the report and writes into DIR (default ``benchmarks/results``): for the full run
``latest.json``, ``latest.md``, ``cost_growth.png`` and ``bench-<date>.json`` (kept for later
comparison); for ``--quick``, ``quick.json``, ``quick.md`` and ``cost_growth_quick.png``. A full
run into the default folder also puts its report, every section and target of it, into
``benchmarks/README.md`` and into the project's README (between the result markers of each).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from benchmarks import coldstart, control, loaders, long_runs, report, single_state, suite, write_results
from benchmarks import weld as weld_bench

RESULTS = Path(__file__).resolve().parent / "results"
README = RESULTS.parent / "README.md"
PROJECT_README = RESULTS.parents[1] / "README.md"
BEGIN, END = "<!-- results: written by python -m benchmarks.run -->", "<!-- /results -->"

SECTIONS = (("single_state", single_state), ("control", control), ("long_runs", long_runs),
            ("coldstart", coldstart), ("weld", weld_bench), ("loaders", loaders))
"""The parts of a run beside the suite's, each with its own table and targets, in report order."""


def readme_with(report_text: str, readme: str, path: Path = README) -> str:
    """``readme`` (the text of ``path``) with the text between its result markers replaced by ``report_text``."""
    head, begin, rest = readme.partition(BEGIN)
    _, end, tail = rest.partition(END)
    if not begin or not end:
        raise ValueError(f"{path}: the markers {BEGIN!r} and {END!r} are missing")
    return f"{head}{BEGIN}\n{report_text.strip()}\n{END}{tail}"


def full_markdown(result: dict, plot_name: str | None = None, previous: dict | None = None) -> str:
    """The suite's report followed by every other part of the run that ``result`` holds."""
    parts = [report.markdown(result, plot_name, previous)]
    parts += [module.markdown(result[key]) for key, module in SECTIONS if key in result]
    return "\n\n".join(part.strip() for part in parts) + "\n"


def recorded_runs(folder: Path = RESULTS) -> list[dict]:
    """The full runs recorded in ``folder`` (``bench-<date>.json``)."""
    return [json.loads(p.read_text()) for p in sorted(folder.glob("bench-*.json"))]


def files(result: dict, previous: dict | None = None) -> dict[str, bytes]:
    """The result's files by name."""
    from serialdyn.figures import figure_bytes

    quick = result["config"]["name"] != "full"
    stem, plot = ("quick", "cost_growth_quick.png") if quick else ("latest", "cost_growth.png")
    data = json.dumps(result, indent=1).encode()
    out = {f"{stem}.json": data, f"{stem}.md": full_markdown(result, f"benchmarks/results/{plot}", previous).encode(),
           plot: figure_bytes(report.growth_figure(result), "png")}
    if not quick:
        stamp = result["environment"]["date"].replace(":", "").replace("-", "")[:15]
        out[f"bench-{stamp}.json"] = data
    return out


def write_readmes(result: dict, previous: dict | None) -> list[Path]:
    """Put the full run's report into ``benchmarks/README.md`` and the project's README."""
    text = full_markdown(result, "benchmarks/results/cost_growth.png", previous)
    written = []
    for path in (README, PROJECT_README):
        written += write_results(path.parent, {path.name: readme_with(text, path.read_text(), path).encode()})
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.run", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes: a check that finishes in under a minute")
    parser.add_argument("--out", type=Path, default=RESULTS, help=f"results folder (default {RESULTS})")
    parser.add_argument("--sweep", action="store_true", help="then the sweeps on Dask (python -m benchmarks.sweep)")
    args = parser.parse_args(argv)
    config = suite.QUICK if args.quick else suite.FULL
    start = time.perf_counter()

    def progress(stage: str) -> None:
        print(f"[{time.perf_counter() - start:6.1f} s] {stage}", file=sys.stderr, flush=True)

    result = suite.run(config, progress)
    result["single_state"] = single_state.run(args.quick)
    result["targets"] += single_state.targets(result["single_state"], args.quick)
    result["control"] = control.run(args.quick)
    result["long_runs"] = long_runs.run(args.quick)
    result["coldstart"] = coldstart.run(args.quick)
    result["weld"] = weld_bench.run(args.quick)
    result["loaders"] = loaders.run(args.quick)
    previous = report.previous_on_other_cpu(result, recorded_runs(args.out)) if not args.quick else None
    written = write_results(args.out, files(result, previous))
    if not args.quick and args.out.resolve() == RESULTS:
        written += write_readmes(result, previous)
    print(full_markdown(result))
    print(f"wrote {', '.join(p.name for p in written)} to {args.out} in {time.perf_counter() - start:.0f} s")
    if args.sweep:
        from benchmarks import sweep

        swept = sweep.main(["--quick"] * args.quick + ["--out", str(args.out)])
    else:
        swept = 0
    failed = (suite.failures(result) + long_runs.failures(result["long_runs"])
              + coldstart.failures(result["coldstart"]) + weld_bench.failures(result["weld"])
              + loaders.failures(result["loaders"]))
    for t in failed:
        print(f"target not met: {t['target']}", file=sys.stderr)
    return 1 if failed or swept else 0


if __name__ == "__main__":
    sys.exit(main())
