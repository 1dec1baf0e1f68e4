"""Side-by-side timings of serialdyn's inverse dynamics against Pinocchio and MuJoCo.

Run ``python -m benchmarks.run`` (``make bench``) or ``python -m benchmarks.run --quick``
(``make bench-quick``); see ``benchmarks/README.md``.
"""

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
