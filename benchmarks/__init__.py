"""Side-by-side timings of serialdyn's inverse dynamics against Pinocchio and MuJoCo.

Run ``python -m benchmarks.run`` (``make bench``) or ``python -m benchmarks.run --quick``
(``make bench-quick``); see ``benchmarks/README.md``.
"""

import sys
from pathlib import Path


def write_results(folder: Path, files: dict[str, bytes]) -> list[Path]:
    """Write each of ``files`` (name -> bytes) into ``folder`` in one rename each; the folder's other
    files (earlier runs, the other benchmarks' results, the sources beside a README) stay."""
    from serialdyn.io.output import write_file

    folder.mkdir(parents=True, exist_ok=True)
    paths = [folder / name for name in files]
    for path, content in zip(paths, files.values(), strict=True):
        write_file(path, content)
    return paths


def exit_status(report: str, failed: list[dict], end: str = "\n") -> int:
    """Print a benchmark's ``report`` and, on stderr, each target it ``failed``; its exit status
    (1 when a target failed)."""
    print(report, end=end)
    for t in failed:
        value = f": {t['value']:.3g} (limit {t['limit']:g})" if "value" in t and "limit" in t else ""
        print(f"target not met: {t['target']}{value}", file=sys.stderr)
    return 1 if failed else 0
