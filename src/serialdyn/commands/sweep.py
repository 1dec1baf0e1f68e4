"""``serialdyn sweep``: a parameter or placement study of a weld, on Dask (``docs/sweeps.md``).

The command parses its options, calls :func:`serialdyn.studies.sweep` and writes its result: the
table of variants, the best ones, the Pareto front, maps, and the weld of the best variant.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from serialdyn.cli import CommandError
from serialdyn.commands._robot import add_robot_arguments, robot_from_args

DEFAULT_OUT = Path("out/sweep")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "sweep",
        help="a parameter or placement study of a weld on a Dask cluster: table, best variants, Pareto front, maps",
        description="Solve the weld of SEAM with every variant of a study file (docs/sweeps.md): robot "
        "parameters, masses, payload, speed, weave, base placement. Runs on a Dask cluster (an embedded "
        "LocalCluster, or --scheduler), streams one Parquet row per variant into DIR/variants, and writes the "
        "table, the best variants, a Pareto front, maps and the weld of the best variant into DIR.",
    )
    add_robot_arguments(p)
    p.add_argument("--seam", type=Path, required=True, metavar="SEAM.toml",
                   help="the seam file, or the name of a shipped seam (ttr_line)")
    p.add_argument("--study", type=Path, required=True, metavar="STUDY.toml",
                   help="the study file, or the name of a shipped study (ttr_weave_frequency, ur5_placement)")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, metavar="DIR",
                   help=f"output folder (default {DEFAULT_OUT})")
    c = p.add_argument_group("where it runs")
    c.add_argument("--scheduler", metavar="ADDRESS",
                   help="a running Dask scheduler (tcp://host:8786, or a scheduler file path) whose workers run "
                        "the sweep; default: an embedded LocalCluster")
    c.add_argument("--workers", type=int, metavar="N",
                   help="worker processes of the embedded LocalCluster (default: one per CPU; 0: no Dask, in "
                        "this process)")
    c.add_argument("--batch", type=int, metavar="N",
                   help="variants per task (default: about one second of work per task)")
    p.add_argument("--resume", action="store_true",
                   help="keep the variants already in DIR/variants and compute the others only")
    p.add_argument("--no-figures", action="store_true", help="no figures for the best variant's weld")
    p.set_defaults(func=run)


def _robot(args: argparse.Namespace):
    # The built-in TTR robot by name keeps its parameters, which ttr.* variables change.
    if args.robot == "ttr" and args.tip is None and not args.lock:
        return "ttr"
    return robot_from_args(args)


def _client(address: str):
    from distributed import Client

    kwargs = {"scheduler_file": address} if Path(address).is_file() else {"address": address}
    try:
        return Client(timeout="10s", **kwargs)
    except (OSError, TimeoutError) as exc:
        raise CommandError(f"--scheduler {address}: cannot reach the Dask scheduler ({exc})") from None


def run(args: argparse.Namespace) -> int:
    try:
        from serialdyn.studies import DatasetError, StudyError, sweep
    except ImportError as exc:
        raise CommandError(f"serialdyn sweep needs the 'cluster' extra (pip install 'serialdyn[cluster]'): "
                           f"{exc}") from None
    from serialdyn.io.output import OutputError, check_writable
    from serialdyn.motion.seamfile import SeamFileError

    if args.scheduler is not None and args.workers is not None:
        raise CommandError("--workers sizes the embedded LocalCluster; with --scheduler the cluster's own "
                           "workers run the sweep")
    if args.workers is not None and args.workers < 0:
        raise CommandError(f"--workers {args.workers}: expected a number of worker processes >= 0")
    if args.batch is not None and args.batch < 1:
        raise CommandError(f"--batch {args.batch}: expected a number of variants >= 1")
    robot = _robot(args)
    try:
        check_writable(args.out)
    except OutputError as exc:
        raise CommandError(str(exc)) from None
    client = _client(args.scheduler) if args.scheduler is not None else None
    done = [0, 0]

    def count(stored: int, total: int) -> None:
        done[:] = [stored, total]

    try:
        result = sweep(robot, args.seam, args.study, client, workers=args.workers, out=args.out,
                       resume=args.resume, batch_size=args.batch, on_batch=count)
    except (StudyError, SeamFileError, DatasetError) as exc:
        raise CommandError(str(exc)) from None
    except KeyboardInterrupt:
        print(f"serialdyn sweep: interrupted; {done[0]} of {done[1]} variants are stored in "
              f"{args.out / 'variants'}: --resume completes the sweep", file=sys.stderr)
        return 130
    finally:
        if client is not None:
            client.close()
    try:
        written = result.write(args.out, weld_figures=not args.no_figures)
    except OutputError as exc:
        raise CommandError(str(exc)) from None
    cols = result.columns
    print(f"{result.variants} variants ({result.computed.size} computed, {result.stored.size} stored before), "
          f"{int(cols['reachable'].sum())} reachable, {int(result.feasible.sum())} feasible; "
          f"{result.elapsed:.3g} s on {result.workers or 'no'} Dask workers")
    for metric, row in result.best().items():
        if row is None:
            print(f"best {metric}: no feasible variant")
            continue
        values = ", ".join(f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}"
                           for k, v in result.values(row).items())
        unit = result.metrics[metric].unit
        print(f"best {metric}: {float(cols[metric][row]):.6g}{'' if unit == '1' else ' ' + unit} at variant "
              f"{int(cols['variant'][row])} ({values})")
    print(f"wrote {len(written)} files to {args.out}")
    return 0
