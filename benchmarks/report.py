"""The benchmark's result as a Markdown report and the cost-growth figure."""

from __future__ import annotations

import numpy as np

from benchmarks import peers
from benchmarks.suite import GIB, REFERENCE, sci

PEER_COLUMNS = (
    (peers.PIN_LOOP, "× pin loop"),
    (peers.pin_parallel_name(1), "× pin ∥1"),
    (peers.pin_parallel_name(2), "× pin ∥2"),
    (peers.MUJOCO_LOOP, "× MuJoCo loop"),
)


def _ratio(x: float | None) -> str:
    if x is None:
        return ""
    return f"{x:.1f}" if x >= 1 else f"{x:.2f}"


def table(rows: list[dict]) -> list[str]:
    head = ["robot", "method", "input", "N", "threads", "ns/sample", *(c for _, c in PEER_COLUMNS),
            "max abs diff", "max rel diff", "note"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        n = sci(r["samples"]) if r["timed"] == r["samples"] else f"{sci(r['timed'])} of {sci(r['samples'])}"
        method = r["method"] if r["ours"] else f"*{r['method']}*"
        ratios = [_ratio(r["ratios"].get(name)) if name != r["method"] else "1" for name, _ in PEER_COLUMNS]
        note = r["note"] + ("; reference" if r["method"] == REFERENCE else "")
        lines.append("| " + " | ".join([
            r["robot"], method, r["given"], n, str(r["threads"]), f"{r['ns']:.1f}", *ratios,
            f"{r['abs_diff']:.1e}", f"{r['rel_diff']:.1e}", note.strip("; "),
        ]) + " |")
    return lines


def _value(t: dict) -> str:
    if t["value"] is None:
        return "not measured"
    if t["unit"] == "bit for bit":
        return "identical" if t["value"] == 1.0 else "different"
    if t["unit"] == "R²":
        return f"R² = {t['value']:.4f}"
    if t["unit"] == "":
        return f"{t['value']:.1e}"
    return f"{t['value']:.3g} {t['unit']}"


def _limit(t: dict) -> str:
    if t["unit"] == "bit for bit":
        return "identical"
    sign = "≤" if t["better"] == "below" else "≥"
    if t["unit"] == "R²":
        return f"R² {sign} {t['limit']:g}"
    return f"{sign} {t['limit']:g} {t['unit']}".strip()


MOVED = 0.2
"""A ratio to Pinocchio "moved" between two runs when it changed by more than this fraction."""


def previous_on_other_cpu(result: dict, runs: list[dict]) -> dict | None:
    """The latest of ``runs`` (full runs, as recorded) made on another CPU than ``result``."""
    cpu = result["environment"]["cpu"]
    others = [r for r in runs if r["environment"]["cpu"] != cpu]
    return max(others, key=lambda r: r["environment"]["date"], default=None)


def moved(result: dict, previous: dict) -> list[tuple[dict, float, float]]:
    """``(row, previous ratio, ratio)`` for the rows whose time over Pinocchio's (2 threads) moved by
    more than :data:`MOVED` from ``previous``'s same row (robot, method, input)."""
    before = {(r["robot"], r["method"], r["given"]): r["ratios"].get(REFERENCE) for r in previous["rows"]}
    out = []
    for r in result["rows"]:
        old, new = before.get((r["robot"], r["method"], r["given"])), r["ratios"].get(REFERENCE)
        if old and new and abs(new / old - 1.0) > MOVED:
            out.append((r, old, new))
    return out


def markdown(result: dict, plot_name: str | None = None, previous: dict | None = None) -> str:
    env, config = result["environment"], result["config"]
    versions = ", ".join(f"{k} {v}" for k, v in env["versions"].items())
    load = "{:.2f}, {:.2f}, {:.2f}".format(*env["load_average_start"])
    load_end = "{:.2f}, {:.2f}, {:.2f}".format(*env["load_average_end"])
    lines = [
        f"Run `{config['name']}` of {env['date']} on {env['cpu']} ({env['cpus']} CPUs, {env['threads']} threads "
        f"for our methods), Python {env['python']}; {versions}. Load average (1, 5, 15 min) "
        f"{load} at the start and {load_end} at the end: above 0.5 or so, other work shared the CPUs.",
        "",
        f"Wall time per sample, median of {config['repeats']} runs after a warm-up (3 where they took over "
        f"{config['budget_s']:g} s together). ×: the peer's time over this row's (above 1: this row is faster). "
        "Peers (in italics) get precomputed q, dq, ddq; \"from t\" rows start from the time samples "
        "and include the motion. Differences are to Pinocchio (`rneaInParallel`, 2 threads) on the same "
        "samples; relative to the largest force of the case. Pinocchio reads UR5's URDF itself, we read it "
        "with `serialdyn.io.load_robot`, MuJoCo gets our model as MJCF.",
        "",
        *table(result["rows"]),
        "",
    ]
    memory = result["memory"]
    lines += [
        "**Memory.** The TTR case with N = "
        f"{sci(memory['samples'])} in chunks of {memory['chunk']} samples ({memory['threads']} threads) in a "
        f"process of its own: peak resident set {memory['peak_rss_bytes'] / GIB:.3f} GiB "
        f"({memory['rss_before_bytes'] / GIB:.3f} GiB before the computation; the forces alone take "
        f"{memory['forces_bytes'] / GIB:.3f} GiB), {memory['seconds']:.2f} s; forces "
        f"{'identical bit for bit to' if memory['identical'] else 'DIFFERENT from'} the unchunked run "
        f"(SHA-256 {memory['digest'][:16]}…).",
        "",
    ]
    growth = result["growth"]
    fits = "; ".join(f"{m}: {f['ns_per_joint']:.1f} ns per joint + {f['ns_intercept']:.1f} ns, R² = {f['r2']:.3f}"
                     for m, f in growth["fits"].items())
    ops = growth["operations_fit"]
    lines += [f"**Cost growth** (random chains, N = {sci(growth['samples'])}, one thread, CPU time, best of the runs; "
              "straight-line fits): "
              f"{fits}. The recursion's array operations per sample: {ops['operations_per_joint']:.1f} per joint + "
              f"{ops['operations_intercept']:.1f}, R² = {ops['r2']:.4f}."
              + (f" Figure: `{plot_name}`." if plot_name else ""), ""]
    startup = result["startup"]
    if startup:
        first = next(iter(startup.values()))
        # Runs recorded before the load average was stored have none.
        load = first.get("load_average")
        busy = f", load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}" if load else ""
        lines += ["**Start-up.** " + "; ".join(f"`{name}`: {s['median_s']:.2f} s" for name, s in startup.items())
                  + f" (wall, median of {len(first['runs_s'])} runs on a warm cache{busy}).", ""]
    pairs: dict[int, dict[str, float]] = {}
    for p in growth["points"]:
        if p.get("threads") == 2:
            pairs.setdefault(p["joints"], {})[p["method"]] = p["ns"]
    if pairs:
        cells = "; ".join(f"{n}: " + ", ".join(f"{m} {ns:.0f} ns" for m, ns in v.items()) for n, v in pairs.items())
        lines += [f"**Random chains on 2 threads** (joints: ns/sample): {cells}.", ""]
    if previous is not None:
        env_prev = previous["environment"]
        changes = moved(result, previous)
        lines += [f"**Against the last run on another CPU** ({env_prev['cpu']}, {env_prev['date']}; this run: "
                  f"{env['cpu']}): the ratios to {REFERENCE} that moved by more than {MOVED:.0%}"
                  + (":" if changes else ": none."), ""]
        if changes:
            lines += ["| robot | method | input | × pin ∥2 before | × pin ∥2 now |", "|---|---|---|---|---|"]
            lines += [f"| {r['robot']} | {r['method']} | {r['given']} | {_ratio(old)} | {_ratio(new)} |"
                      for r, old, new in changes]
            lines.append("")
    quick = config["name"] != "full"
    lines += ["**Targets** (issues 5 and 13; they apply at the full sizes, N = 1e7 for TTR and 1e6 for UR5 and "
              "Panda" + ("; this quick run checks only the rows marked checked" if quick else "") + "):", "",
              "| target | measured | required | met | checked |", "|---|---|---|---|---|"]
    for t in result["targets"]:
        met = "—" if t["met"] is None else ("yes" if t["met"] else "**no**")
        lines.append(f"| {t['target']} | {_value(t)} | {_limit(t)} | {met} | {'yes' if t['checked'] else 'no'} |")
    lines.append("")
    return "\n".join(lines)


def growth_figure(result: dict):
    """ns/sample against the number of joints, one line per method, with the fitted lines."""
    from matplotlib.figure import Figure

    growth = result["growth"]
    fig = Figure(figsize=(6.4, 5.0), layout="constrained")
    ax = fig.add_subplot()
    for method, fit in growth["fits"].items():
        pts = [p for p in growth["points"] if p["method"] == method and p.get("threads", 1) == 1]
        n = np.array([p["joints"] for p in pts])
        line, = ax.plot(n, [p["ns"] for p in pts], "o-", label=method)
        ax.plot(n, fit["ns_per_joint"] * n + fit["ns_intercept"], ":", color=line.get_color(), linewidth=1)
    recursion = [p for p in growth["points"] if p.get("operations") is not None]
    if recursion:
        ops = ax.twinx()
        ops.plot([p["joints"] for p in recursion], [p["operations"] for p in recursion], "s--", color="0.55",
                 markersize=4, linewidth=1, label="recursion: array operations (right axis)")
        ops.set_ylabel("array operations per sample (recursion)")
        ops.set_ylim(bottom=0)
    ax.set_xlabel("joints n")
    ax.set_ylabel("ns per sample (one thread)")
    ax.set_title(f"Inverse dynamics of random chains, N = {sci(growth['samples'])}")
    ax.set_xticks(sorted({p["joints"] for p in growth["points"]}))
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    # Below the axes, where the legend cannot cover the curves.
    fig.legend(loc="outside lower center", ncols=2, fontsize="small")
    return fig
