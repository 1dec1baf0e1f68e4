"""The self-contained HTML report of an output folder.

One file, with plotly.js inlined (it opens offline and asks nothing of the network): the robot
in 3D along the weld with a time slider (play, pause, scrub), the time plots whose cursor
follows the slider, the values of the tables at the slider's time (the CSV's own text), the
summary with its tables and parameters, and links to the folder's files. It is built from the
folder's files alone (``scene.json``, the CSVs, ``summary.md``), so ``serialdyn report DIR``
rebuilds it from a folder written before.
"""

from __future__ import annotations

import io
import json
from collections.abc import Mapping
from functools import cache
from html import escape

import numpy as np

from serialdyn.figures.reduce import envelope
from serialdyn.report.markdown import to_html
from serialdyn.report.scene import Scene

PLOT_COLUMNS = 1200
"""Envelope columns of the report's time plots (about their width in pixels, twice)."""

LINKED = (".csv", ".md", ".png", ".svg", ".pdf", ".eps", ".json")


class ReportError(ValueError):
    """An output folder the report cannot be built from; the message says what is missing.

    Examples
    --------
    >>> try:
    ...     report_html({"summary.md": b"# run"})
    ... except ReportError as exc:
    ...     print(str(exc).split(";")[0])
    scene.json: missing from the folder
    """


@cache
def plotly_js() -> str:
    """plotly.js, minified, from the plotly package (no network at build or view time)."""
    from plotly.offline import get_plotlyjs

    return get_plotlyjs()


def _table(files: Mapping[str, bytes], name: str) -> tuple[list[str], list[str], np.ndarray]:
    if name not in files:
        raise ReportError(f"{name}: missing from the folder; the report plots its columns")
    text = files[name].decode()
    lines = text.splitlines()
    header = lines[0].split(",")
    data = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)
    return header, lines[1:], data


def _column(header: list[str], name: str, csv: str) -> int:
    try:
        return header.index(name)
    except ValueError:
        raise ReportError(f"{csv}: no column {name!r}; its columns: {', '.join(header)}") from None


def report_data(scene: Scene, files: Mapping[str, bytes]) -> dict:
    """What the page's script draws: the scene, the plots' series (reduced to their envelope) and,
    for each frame, the CSV rows the readout tables print."""
    tables = {}

    def table(name):
        if name not in tables:
            tables[name] = _table(files, name)
        return tables[name]

    plots = []
    for plot in scene.plots:
        header, _, data = table(plot.csv)
        t = data[:, 0]
        series = []
        for col in plot.columns:
            x, y = envelope(t, data[:, _column(header, col, plot.csv)], PLOT_COLUMNS)
            series.append({"name": col, "x": x.tolist(), "y": y.tolist()})
        plots.append({"title": plot.title, "ylabel": plot.ylabel, "log": plot.log, "series": series})
    readouts = []
    for plot in scene.readout:
        header, rows, data = table(plot.csv)
        if data.shape[0] <= max(scene.index):
            raise ReportError(f"{plot.csv}: {data.shape[0]} rows, the scene shows row {max(scene.index)}")
        cols = [_column(header, c, plot.csv) for c in plot.columns]
        values = []
        for k in scene.index:
            cells = rows[k].split(",")
            values.append([cells[c] for c in cols])
        readouts.append({"title": plot.title, "csv": plot.csv, "columns": list(plot.columns), "values": values})
    events = [{"kind": e.kind, "label": e.label, "t": e.t, "p": list(e.position)} for e in scene.events]
    return {"title": scene.title, "case": scene.case, "t": scene.t, "index": scene.index,
            "origins": scene.origins, "axes": scene.axes, "tool": scene.tool, "seam": scene.seam,
            "path": scene.path, "path_label": scene.path_label, "joint_names": list(scene.joint_names),
            "curves": [{"label": c.label, "points": c.points} for c in scene.curves],
            "events": events, "plots": plots, "readouts": readouts}


def _json_script(data: dict) -> str:
    # "</" would end the script element early.
    return json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")


def report_html(files: Mapping[str, bytes]) -> bytes:
    """``report.html`` of an output folder given as ``{file name: bytes}`` (``scene.json``, the CSVs
    it names, ``summary.md``).

    Examples
    --------
    >>> from serialdyn.report import ttr_scene
    >>> from serialdyn.robots.ttr.case import paper_case
    >>> case = paper_case(samples=101)
    >>> files = {**case.files(figures=False), "scene.json": ttr_scene(case).to_json()}
    >>> page = report_html(files)
    >>> page.startswith(b"<!DOCTYPE html>"), b"https://" in page.split(b"<script")[0]  # self-contained
    (True, False)
    """
    if "scene.json" not in files:
        raise ReportError("scene.json: missing from the folder; write the folder with --html "
                          "(serialdyn ttr --html, serialdyn weld ... --html, serialdyn track ... --html)")
    scene = Scene.from_json(files["scene.json"])
    data = report_data(scene, files)
    summary = to_html(files["summary.md"].decode()) if "summary.md" in files else ""
    links = "".join(f'<li><a href="{escape(n)}">{escape(n)}</a></li>' for n in sorted(files)
                    if n.endswith(LINKED) and not n.startswith("."))
    page = _PAGE.format(
        title=escape(scene.title), case=escape(scene.case), plotly=plotly_js(), data=_json_script(data),
        summary=summary, links=links, script=_SCRIPT, style=_STYLE,
        plots="".join(f'<div class="plot" id="plot{k}"></div>' for k in range(len(data["plots"]))),
    )
    return page.encode()


_STYLE = """
body { font-family: system-ui, -apple-system, "DejaVu Sans", sans-serif; margin: 0 1.5rem 2rem; color: #222; }
h1 { font-size: 1.5rem; margin: 1rem 0 0.2rem; } .case { color: #555; margin: 0 0 0.8rem; }
#main { display: grid; grid-template-columns: minmax(0, 1.15fr) minmax(0, 1fr); gap: 1rem; }
#robot3d { height: 620px; border: 1px solid #ddd; }
.plot { height: 200px; border: 1px solid #eee; margin-bottom: 4px; }
#controls { display: flex; align-items: center; gap: 0.8rem; margin: 0.6rem 0; }
#readouts { display: flex; flex-wrap: wrap; gap: 0 2.5rem; }
#slider { flex: 1; } #time { font-variant-numeric: tabular-nums; min-width: 9rem; }
button { font-size: 1rem; padding: 0.2rem 0.9rem; }
table { border-collapse: collapse; margin: 0.4rem 0 1rem; font-size: 0.85rem; }
th, td { border: 1px solid #ccc; padding: 0.15rem 0.5rem; text-align: right; }
th { background: #f3f3f3; } td:first-child, th:first-child { text-align: left; }
.readout td { font-variant-numeric: tabular-nums; }
code { background: #f4f4f4; padding: 0 0.2rem; }
"""

_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title}</title>
<style>{style}</style>
<script>{plotly}</script>
</head><body>
<h1>{title}</h1>
<p class="case">{case}</p>
<div id="controls"><button id="play" type="button">Play</button>
<input id="slider" type="range" min="0" max="0" value="0" step="1" aria-label="time">
<span id="time"></span><button id="view" type="button">Zoom on the seam</button></div>
<div id="main"><div id="robot3d"></div><div id="plots">{plots}</div></div>
<div id="readouts"></div>
<h2>Files</h2><ul class="files">{links}</ul>
<h2>Summary</h2>
<div id="summary">{summary}</div>
<script type="application/json" id="report-data">{data}</script>
<script>{script}</script>
</body></html>
"""

_SCRIPT = r"""
"use strict";
const D = JSON.parse(document.getElementById("report-data").textContent);
const F = D.t.length;
const slider = document.getElementById("slider");
const timeLabel = document.getElementById("time");
const playButton = document.getElementById("play");
const sceneDiv = document.getElementById("robot3d");
const plotDivs = D.plots.map((_, k) => document.getElementById("plot" + k));
const TIP_COLOR = "#ff00ff";
const config = {displaylogo: false, responsive: true};

function xyz(points) {
  return [points.map(p => p[0]), points.map(p => p[1]), points.map(p => p[2])];
}
function segments(segs) {
  const x = [], y = [], z = [];
  for (const [a, b] of segs) { x.push(a[0], b[0], null); y.push(a[1], b[1], null); z.push(a[2], b[2], null); }
  return [x, y, z];
}
function robotXYZ(k) {
  const tool = D.tool[k];
  return [xyz(D.origins[k]), segments(D.axes[k]), xyz(tool), xyz([tool[tool.length - 1]])];
}
const EVENT_STYLE = {singular: ["#d62728", "diamond"], limit: ["#ff7f0e", "square"], step: ["#9467bd", "cross"],
                     shift: ["#17becf", "circle"]};
const EVENT_NAME = {singular: "singular", limit: "joint limit", step: "force step", shift: "seam deviates"};
const traces = [];
const [sx, sy, sz] = xyz(D.seam);
traces.push({type: "scatter3d", mode: "lines", name: "seam (programmed)", x: sx, y: sy, z: sz,
             line: {color: "#000000", width: 5}, hoverinfo: "name"});
const CURVE_COLORS = ["#2ca02c", "#8c564b", "#17becf"];
D.curves.forEach((c, k) => {
  const [cx, cy, cz] = xyz(c.points);
  traces.push({type: "scatter3d", mode: "lines", name: c.label, x: cx, y: cy, z: cz,
               line: {color: CURVE_COLORS[k % CURVE_COLORS.length], width: 4, dash: "dash"}, hoverinfo: "name"});
});
const [px, py, pz] = xyz(D.path);
traces.push({type: "scatter3d", mode: "lines", name: D.path_label + " (traced)", x: px, y: py, z: pz,
             line: {color: "#1f77b4", width: 2}, hoverinfo: "name"});
for (const kind of Object.keys(EVENT_STYLE)) {
  const ev = D.events.filter(e => e.kind === kind);
  if (!ev.length) continue;
  const [ex, ey, ez] = xyz(ev.map(e => e.p));
  traces.push({type: "scatter3d", mode: "markers", name: EVENT_NAME[kind], x: ex, y: ey, z: ez,
               text: ev.map(e => e.label + " at t = " + e.t.toPrecision(6) + " s"), hoverinfo: "text",
               marker: {color: EVENT_STYLE[kind][0], symbol: EVENT_STYLE[kind][1], size: 4}});
}
const ROBOT = traces.length;
const [links, axes, tool, tip] = robotXYZ(0);
traces.push({type: "scatter3d", mode: "lines+markers", name: "links (joint origins)", x: links[0], y: links[1],
             z: links[2], line: {color: "#7f7f7f", width: 10}, marker: {color: "#404040", size: 4},
             hoverinfo: "name"});
traces.push({type: "scatter3d", mode: "lines", name: "joint axes", x: axes[0], y: axes[1], z: axes[2],
             line: {color: "#ff7f0e", width: 6}, hoverinfo: "name"});
traces.push({type: "scatter3d", mode: "lines", name: "tool and torch", x: tool[0], y: tool[1], z: tool[2],
             line: {color: "#2ca02c", width: 8}, hoverinfo: "name"});
traces.push({type: "scatter3d", mode: "markers", name: D.path_label, x: tip[0], y: tip[1], z: tip[2],
             marker: {color: TIP_COLOR, size: 7}, hoverinfo: "name"});
const ROBOT_TRACES = [ROBOT, ROBOT + 1, ROBOT + 2, ROBOT + 3];

function bounds(all) {
  const lo = [0, 1, 2].map(i => Math.min(...all.map(p => p[i])));
  const hi = [0, 1, 2].map(i => Math.max(...all.map(p => p[i])));
  const half = Math.max(...[0, 1, 2].map(i => hi[i] - lo[i])) / 2 * 1.05;
  return [0, 1, 2].map(i => [(lo[i] + hi[i]) / 2 - half, (lo[i] + hi[i]) / 2 + half]);
}
const curvePoints = D.curves.flatMap(c => c.points);
const box = bounds(D.origins.flat().concat(D.tool.flat(), D.seam, D.path, curvePoints));
const seamBox = bounds(D.seam.concat(D.path, curvePoints, D.tool.map(tl => tl[tl.length - 1])));
Plotly.newPlot(sceneDiv, traces, {
  margin: {l: 0, r: 0, t: 0, b: 0}, showlegend: true, legend: {x: 0, y: 1, bgcolor: "rgba(255,255,255,0.7)"},
  uirevision: "keep",
  scene: {aspectmode: "cube", xaxis: {title: {text: "x0 [m]"}, range: box[0]},
          yaxis: {title: {text: "y0 [m]"}, range: box[1]}, zaxis: {title: {text: "z0 [m]"}, range: box[2]},
          camera: {eye: {x: 1.3, y: -1.3, z: 0.8}}},
}, config);

const COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"];
D.plots.forEach((plot, k) => {
  const series = plot.series.map((s, j) => ({type: "scatter", mode: "lines", name: s.name, x: s.x, y: s.y,
                                             line: {color: COLORS[j % COLORS.length], width: 1.3}}));
  Plotly.newPlot(plotDivs[k], series, {
    title: {text: plot.title, font: {size: 13}}, margin: {l: 60, r: 10, t: 30, b: 30},
    xaxis: {title: {text: "t [s]"}}, yaxis: {title: {text: plot.ylabel}, type: plot.log ? "log" : "linear"},
    legend: {orientation: "v", x: 1.02, y: 1}, showlegend: true,
    shapes: [{type: "line", xref: "x", yref: "paper", x0: D.t[0], x1: D.t[0], y0: 0, y1: 1,
              line: {color: "#d62728", width: 1.5}}],
  }, config);
});

const readouts = document.getElementById("readouts");
const readoutCells = D.readouts.map((r) => {
  const div = document.createElement("div");
  const h = document.createElement("h3");
  h.textContent = r.title;
  const table = document.createElement("table");
  table.className = "readout";
  table.dataset.csv = r.csv;
  const body = table.createTBody();
  const cells = r.columns.map((c) => {
    const row = body.insertRow();
    const th = document.createElement("th");
    th.textContent = c;
    row.appendChild(th);
    const td = row.insertCell();
    td.dataset.col = c;
    return td;
  });
  div.append(h, table);
  readouts.appendChild(div);
  return cells;
});

let frame = 0;
function setFrame(k) {
  frame = Math.max(0, Math.min(F - 1, k | 0));
  slider.value = String(frame);
  const t = D.t[frame];
  timeLabel.textContent = "t = " + t.toFixed(3) + " s (row " + D.index[frame] + ")";
  const [l, a, tl, tp] = robotXYZ(frame);
  Plotly.restyle(sceneDiv, {x: [l[0], a[0], tl[0], tp[0]], y: [l[1], a[1], tl[1], tp[1]],
                            z: [l[2], a[2], tl[2], tp[2]]}, ROBOT_TRACES);
  for (const div of plotDivs) Plotly.relayout(div, {"shapes[0].x0": t, "shapes[0].x1": t});
  D.readouts.forEach((r, j) => {
    r.values[frame].forEach((v, c) => { readoutCells[j][c].textContent = v; });
  });
}
slider.max = String(F - 1);
slider.addEventListener("input", () => setFrame(Number(slider.value)));
let timer = null;
function pause() { if (timer !== null) { clearInterval(timer); timer = null; } playButton.textContent = "Play"; }
function play() {
  if (frame >= F - 1) setFrame(0);
  playButton.textContent = "Pause";
  timer = setInterval(() => { if (frame >= F - 1) pause(); else setFrame(frame + 1); }, 1000 / 24);
}
playButton.addEventListener("click", () => (timer === null ? play() : pause()));
setFrame(0);
const viewButton = document.getElementById("view");
let whole = true;
viewButton.addEventListener("click", () => {
  whole = !whole;
  const b = whole ? box : seamBox;
  Plotly.relayout(sceneDiv, {"scene.xaxis.range": b[0], "scene.yaxis.range": b[1], "scene.zaxis.range": b[2]});
  viewButton.textContent = whole ? "Zoom on the seam" : "Whole robot";
});
window.serialdynReport = {data: D, setFrame, frame: () => frame, plots: plotDivs, scene: sceneDiv};
"""
