"""One run as one self-contained HTML page: what happened, when, and why.

The JSON report (executive.views.report) is complete but hard to read; this page
shows the same facts for a person: the safety verdict first, a timeline of
the behaviours per tick with the abort marked, how every object was typed
and why, the PDDL problem the planner was given, the plan (with its
explanations when the report has them), the camera pictures before and
after, the tree pictures, and the timings.

The page is ONE file with no external fetches: CSS inline, pictures
embedded as base64 data URIs, the timeline an inline SVG, no script. A
Content-Security-Policy meta tag forbids any load that is not a data URI,
so even a name that slipped through cannot reach the network. Everything
taken from the report is HTML-escaped: item names, kinds and evidence come
from user files and from a knowledge graph.

`python -m executive report REPORT.json --html OUT [--snapshots DIR]`
calls `main_report`.
"""

from __future__ import annotations

import base64
import hashlib
import json
import re
from collections.abc import Iterable, Sequence
from html import escape as _escape
from pathlib import Path
from typing import Any

from executive.errors import EXIT_OK, InputError

# Phase colours: the same phase reads the same wherever it appears.
PHASE_COLOURS = {
    "approach": "#6baed6", "navigate": "#9ecae1", "open": "#fdae6b", "close": "#fd8d3c",
    "grasp": "#74c476", "carry": "#31a354", "place": "#a1d99b", "cut": "#9e9ac8",
    "peel": "#bcbddc", "turn_on": "#fdd0a2", "turn_off": "#e6550d", "wait": "#d9d9d9",
    "retract": "#c7e9c0", "planning": "#bdbdbd",
}
EXTRA_COLOURS = ("#8dd3c7", "#bebada", "#fb8072", "#80b1d3", "#fdb462", "#b3de69",
                 "#fccde5", "#bc80bd", "#ccebc5", "#ffed6f")

TIMING_MEANING = {
    "ontology": "classifying the scene's kinds at load time (before the run)",
    "snapshot": "reading the world back from the simulation when the abort landed",
    "mapping": "turning that world into the PDDL problem",
    "planning": "Fast Downward (LAMA-first) solving it",
    "abort_to_plan": "from the abort request to a plan in hand (wall clock)",
    "cleanup": "from the start of replanning to the end of the cleanup (wall clock)",
}

CSS = """
:root { --ok: #1a7f37; --bad: #cf222e; --ink: #1f2328; --muted: #656d76; --line: #d0d7de; }
* { box-sizing: border-box; }
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Helvetica, Arial, sans-serif;
       color: var(--ink); margin: 0 auto; max-width: 1200px; padding: 24px; background: #fff; }
h1 { font-size: 26px; margin: 0 0 4px; }
h2 { font-size: 19px; margin: 32px 0 8px; padding-bottom: 4px;
     border-bottom: 1px solid var(--line); }
.sub { color: var(--muted); margin: 0 0 16px; }
.verdict { border-radius: 10px; padding: 18px 24px; color: #fff; margin: 16px 0; }
.verdict.safe { background: var(--ok); }
.verdict.unsafe { background: var(--bad); }
.verdict .big { font-size: 34px; font-weight: 700; letter-spacing: .5px; }
.verdict ul { margin: 8px 0 0; padding-left: 22px; font-size: 16px; }
.facts { display: flex; flex-wrap: wrap; gap: 8px 28px; margin: 8px 0; }
.facts div b { display: block; color: var(--muted); font-weight: 500; font-size: 12px;
               text-transform: uppercase; letter-spacing: .4px; }
table { border-collapse: collapse; width: 100%; font-size: 14px; }
th, td { text-align: left; padding: 5px 8px; border-bottom: 1px solid var(--line);
         vertical-align: top; }
th { background: #f6f8fa; font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
code, pre { font: 13px/1.4 ui-monospace, SFMono-Regular, Menlo, Consolas, monospace; }
pre { background: #f6f8fa; border: 1px solid var(--line); border-radius: 6px; padding: 10px;
      overflow-x: auto; white-space: pre; }
details { margin: 6px 0; }
summary { cursor: pointer; font-weight: 600; }
.badge { display: inline-block; border-radius: 10px; padding: 0 8px; font-size: 12px;
         background: #eaeef2; }
.src-properties { background: #ddf4ff; } .src-ontology { background: #dafbe1; }
.src-endpoint { background: #fbefff; } .src-cache { background: #fff8c5; }
.src-default { background: #ffebe9; }
ol.plan li { margin: 4px 0; }
ol.plan .why { color: var(--muted); display: block; font-size: 14px; }
.pictures { display: flex; flex-wrap: wrap; gap: 16px; }
.pictures figure { flex: 1 1 300px; max-width: 480px; }
figure { margin: 0; }
figure img { border: 1px solid var(--line); border-radius: 6px; width: 100%; height: auto; }
figcaption { color: var(--muted); font-size: 13px; }
.tree img { max-width: 100%; height: auto; background: #fff; }
.bar { display: inline-block; height: 10px; background: #9ecae1; border-radius: 2px; }
.timeline { overflow-x: auto; }
.legend span { display: inline-block; margin-right: 14px; font-size: 13px; }
.legend i { display: inline-block; width: 12px; height: 12px; border-radius: 2px;
            vertical-align: -1px; margin-right: 4px; }
.muted { color: var(--muted); }
"""


def _e(value: Any) -> str:
    """Escape anything for HTML text and attribute values (quotes included)."""
    return _escape("" if value is None else str(value), quote=True)


def _phase_colour(phase: str) -> str:
    if phase in PHASE_COLOURS:
        return PHASE_COLOURS[phase]
    digest = hashlib.sha1(phase.encode("utf-8")).digest()
    return EXTRA_COLOURS[digest[0] % len(EXTRA_COLOURS)]


def _num(value: Any, default: float = 0.0) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return default


def _int(value: Any, default: int = 0) -> int:
    try:
        return int(value)
    except (TypeError, ValueError):
        return default


# ---------------------------------------------------------------- timeline

def _bars(phases: Sequence[tuple[int, str]], end: int) -> list[tuple[int, int, str]]:
    """(start, stop, phase) per phase: a phase lasts until the next one in its lane."""
    bars = []
    for i, (tick, phase) in enumerate(phases):
        stop = phases[i + 1][0] if i + 1 < len(phases) else end
        bars.append((tick, max(stop, tick + 1), phase))
    return bars


def timeline_svg(report: dict[str, Any], width: int = 1140) -> str:
    """The behaviours per tick as an inline SVG Gantt chart.

    One lane per recipe step (its phases), one lane for the planner, one for
    the cleanup phases (phases logged with step None), a red line where the
    abort was requested and markers for the snapshot events. Hovering a bar
    shows its phase and ticks (SVG <title>)."""
    ticks = max(_int(report.get("ticks")), 1)
    phases = [(_int(p[0]), p[1], str(p[2])) for p in report.get("phases") or []
              if isinstance(p, (list, tuple)) and len(p) >= 3]
    steps = [s for s in report.get("steps") or [] if isinstance(s, dict)]
    events = [(_int(e[0]), str(e[1])) for e in report.get("events") or []
              if isinstance(e, (list, tuple)) and len(e) >= 2]
    abort = report.get("abort") if isinstance(report.get("abort"), dict) else None
    sim_time = _num(report.get("sim_time"))
    label_w, right_pad, lane_h, top = 230, 16, 30, 46
    plot_w = width - label_w - right_pad

    def x(tick: float) -> float:
        return label_w + min(max(tick, 0), ticks) / ticks * plot_w

    lanes: list[tuple[str, list[tuple[int, int, str]], tuple[int, int, str] | None]] = []
    for step in steps:
        index = step.get("index")
        start = _int(step.get("started_tick"))
        stop = step.get("ended_tick")
        stop_tick = _int(stop, ticks) if stop is not None else ticks
        own = [(t, ph) for t, s, ph in phases if s == index]
        describe = str(step.get("step", ""))
        label = describe if describe.startswith(f"{index}.") else f"{index}. {describe}"
        lanes.append((f"step {label}", _bars(own, stop_tick),
                      (start, stop_tick, str(step.get("status", "")))))
    inserted = [t for t, ev in events if ev == "cleanup inserted"]
    planning: list[tuple[int, int, str]] = []
    if abort is not None and inserted and _planned(report):
        begin = _int(abort.get("preempted_tick", abort.get("requested_tick")))
        planning.append((begin, max(inserted[0], begin + 1), "planning"))
    cleanup = [(t, ph) for t, s, ph in phases if s is None]
    if planning:
        lanes.append(("replanning", planning, None))
    if cleanup:
        lanes.append(("cleanup (plan actions)", _bars(cleanup, ticks), None))
    height = top + lane_h * max(len(lanes), 1) + 44
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'viewBox="0 0 {width} {height}" role="img" aria-label="timeline of the run" '
           'font-family="system-ui, Helvetica, Arial, sans-serif" font-size="12">']
    # axis with gridlines at a round tick step
    step_ticks = _nice_step(ticks)
    axis_y = top + lane_h * max(len(lanes), 1)
    for t in range(0, ticks + 1, step_ticks):
        xx = x(t)
        seconds = f" ({t * sim_time / ticks:.0f} s)" if sim_time else ""
        out.append(f'<line x1="{xx:.1f}" y1="{top - 6}" x2="{xx:.1f}" y2="{axis_y}" '
                   'stroke="#eaeef2"/>')
        out.append(f'<text x="{xx:.1f}" y="{axis_y + 16}" text-anchor="middle" fill="#656d76">'
                   f'{t}{_e(seconds) if t else ""}</text>')
    out.append(f'<text x="{label_w + plot_w / 2:.0f}" y="{axis_y + 34}" text-anchor="middle" '
               'fill="#656d76">tick</text>')
    for row, (label, bars, frame) in enumerate(lanes):
        y = top + row * lane_h
        short = label if len(label) <= 34 else label[:33] + "…"
        out.append(f'<text x="{label_w - 8}" y="{y + lane_h / 2 + 4}" text-anchor="end">'
                   f'<title>{_e(label)}</title>{_e(short)}</text>')
        if frame is not None:
            f0, f1, status = frame
            colour = {"failed": "#cf222e", "preempted": "#bf8700"}.get(status, "#8c959f")
            out.append(f'<rect x="{x(f0):.1f}" y="{y + 3}" width="{max(x(f1) - x(f0), 1):.1f}" '
                       f'height="{lane_h - 6}" fill="none" stroke="{colour}" '
                       f'stroke-dasharray="3 2" rx="3"><title>{_e(label)}: {_e(status)}, '
                       f'ticks {f0}–{f1}</title></rect>')
        for b0, b1, phase in bars:
            x0, x1 = x(b0), x(b1)
            bar_w = max(x1 - x0, 1.0)
            out.append(f'<rect x="{x0:.1f}" y="{y + 6}" width="{bar_w:.1f}" height="{lane_h - 12}" '
                       f'fill="{_phase_colour(phase)}" stroke="#fff" stroke-width="0.5">'
                       f'<title>{_e(phase)}: ticks {b0}–{b1}</title></rect>')
            if bar_w > 7 * len(phase) + 6:
                out.append(f'<text x="{x0 + bar_w / 2:.1f}" y="{y + lane_h / 2 + 4}" '
                           f'text-anchor="middle" fill="#1f2328">{_e(phase)}</text>')
    for tick, event in events:
        xx = x(tick)
        out.append(f'<path d="M{xx - 4:.1f},{top - 16} L{xx + 4:.1f},{top - 16} L{xx:.1f},'
                   f'{top - 8} Z" fill="#57606a"><title>{_e(event)} (tick {tick})</title></path>')
    if abort is not None:
        tick = _int(abort.get("requested_tick"))
        xx = x(tick)
        text = f"{abort.get('kind', 'abort')} ({abort.get('source', '?')}) at tick {tick}"
        anchor = "start" if xx < label_w + plot_w * 0.7 else "end"
        dx = 5 if anchor == "start" else -5
        out.append(f'<line x1="{xx:.1f}" y1="{top - 22}" x2="{xx:.1f}" y2="{axis_y}" '
                   'stroke="#cf222e" stroke-width="2.5"/>')
        out.append(f'<text x="{xx + dx:.1f}" y="{top - 26}" text-anchor="{anchor}" '
                   f'fill="#cf222e" font-weight="700">{_e(text)}</text>')
    for nested in report.get("nested_requests") or []:
        if not isinstance(nested, dict):
            continue
        tick = _int(nested.get("requested_tick"))
        xx = x(tick)
        out.append(f'<line x1="{xx:.1f}" y1="{top - 6}" x2="{xx:.1f}" y2="{axis_y}" '
                   'stroke="#cf222e" stroke-width="1.5" stroke-dasharray="4 3">'
                   f'<title>nested {_e(nested.get("kind"))} from {_e(nested.get("source"))} '
                   f'at tick {tick}</title></line>')
    if not lanes:
        out.append(f'<text x="{label_w}" y="{top + 18}" fill="#656d76">no phases recorded</text>')
    out.append("</svg>")
    return "\n".join(out)


def _planned(report: dict[str, Any]) -> bool:
    """A planner (or the safe stop) made the cleanup; a drop installs an empty one."""
    return report.get("plan_source") not in (None, "none")


def _nice_step(ticks: int) -> int:
    for step in (10, 20, 25, 50, 100, 200, 250, 500, 1000, 2000, 2500, 5000, 10_000):
        if ticks / step <= 12:
            return step
    return max(ticks // 10, 1)


def _legend(report: dict[str, Any]) -> str:
    names = dict.fromkeys(str(p[2]) for p in report.get("phases") or []
                          if isinstance(p, (list, tuple)) and len(p) >= 3)
    if report.get("abort") and _planned(report) and any(
            isinstance(e, (list, tuple)) and len(e) > 1 and e[1] == "cleanup inserted"
            for e in report.get("events") or []):
        names["planning"] = None
    spans = "".join(f'<span><i style="background:{_phase_colour(n)}"></i>{_e(n)}</span>'
                    for n in names)
    events = "; ".join(f"{_e(e[1])} at tick {_e(e[0])}" for e in report.get("events") or []
                       if isinstance(e, (list, tuple)) and len(e) > 1)
    text = f'<div class="legend">{spans}</div>'
    if events:
        text += f'<p class="muted">▼ events: {events}</p>'
    return text


# ---------------------------------------------------------------- sections

def _verdict(report: dict[str, Any]) -> str:
    safe = bool(report.get("safe"))
    violations = [str(v) for v in report.get("violations") or []]
    outcome = report.get("outcome", "?")
    head = "SAFE" if safe else "NOT SAFE"
    detail = ("the final world satisfies every safety rule"
              if safe else f"{len(violations)} violation{'s' if len(violations) != 1 else ''}")
    items = "".join(f"<li>{_e(v)}</li>" for v in violations)
    reason = report.get("reason") if isinstance(report.get("reason"), dict) else {}
    why = (f"<div>reason <code>{_e(reason.get('code'))}</code>: {_e(reason.get('message'))}"
           "</div>" if reason else "")
    return (f'<section class="verdict {"safe" if safe else "unsafe"}" id="verdict">'
            f'<div class="big">{head}</div>'
            f"<div>outcome <b>{_e(outcome)}</b>, exit code {_e(report.get('exit_code', '?'))}: "
            f"{_e(detail)}</div>{why}{f'<ul>{items}</ul>' if items else ''}</section>")


def _lifecycle(report: dict[str, Any]) -> str:
    """The interruption's states, in order, with their ticks and times."""
    moves = [m for m in report.get("lifecycle") or [] if isinstance(m, dict)]
    if not moves:
        return "<p class='muted'>no lifecycle recorded</p>"
    rows = "".join(
        f"<tr><td class='num'>{_e(m.get('tick'))}</td><td>{_e(m.get('request') or '-')}</td>"
        f"<td><b>{_e(m.get('state'))}</b></td><td class='num'>{_num(m.get('ms')):.1f}</td></tr>"
        for m in moves)
    reasons = "".join(f"<li><code>{_e(r.get('code'))}</code> {_e(r.get('message'))}</li>"
                      for r in report.get("reasons") or [] if isinstance(r, dict))
    return ("<table><tr><th>tick</th><th>request</th><th>state</th><th>ms since start</th>"
            f"</tr>{rows}</table>" + (f"<p><b>reasons</b></p><ul>{reasons}</ul>"
                                      if reasons else ""))


def _facts(report: dict[str, Any]) -> str:
    abort = report.get("abort") if isinstance(report.get("abort"), dict) else None
    facts = [("recipe", report.get("recipe")), ("scene", report.get("scene")),
             ("outcome", report.get("outcome")), ("ticks", report.get("ticks")),
             ("sim time", f"{_num(report.get('sim_time')):.2f} s"),
             ("domain", report.get("domain")),
             ("cleanup attempts", report.get("cleanup_attempts"))]
    if abort is not None:
        facts += [("abort", f"{abort.get('kind')} from {abort.get('source')}"),
                  ("requested / preempted",
                   f"tick {abort.get('requested_tick')} / {abort.get('preempted_tick')}"),
                  ("during step", abort.get("during_step"))]
    if report.get("escalated_to_safe_stop"):
        facts.append(("escalated", "to the safe stop"))
    cells = "".join(f"<div><b>{_e(k)}</b>{_e(v if v is not None else '-')}</div>"
                    for k, v in facts)
    return f'<div class="facts">{cells}</div>'


def _steps_table(report: dict[str, Any]) -> str:
    rows = "".join(
        f"<tr><td class='num'>{_e(s.get('index'))}</td><td>{_e(s.get('step'))}</td>"
        f"<td>{_e(s.get('status'))}</td><td class='num'>{_e(s.get('started_tick'))}</td>"
        f"<td class='num'>{_e(s.get('ended_tick'))}</td></tr>"
        for s in report.get("steps") or [] if isinstance(s, dict))
    if not rows:
        return "<p class='muted'>no steps began</p>"
    return ("<table><tr><th>#</th><th>step</th><th>status</th><th>started tick</th>"
            f"<th>ended tick</th></tr>{rows}</table>")


def _classification(report: dict[str, Any]) -> str:
    classes = report.get("classification") or {}
    scope = set(report.get("scope") or [])
    final_items = (report.get("final_state") or {}).get("items") or {}
    rows = []
    for name in sorted(classes):
        c = classes[name] if isinstance(classes[name], dict) else {}
        source = str(c.get("source", ""))
        css = re.sub(r"[^a-z]", "", source.lower())
        where = final_items.get(name, {}).get("at") if isinstance(final_items.get(name),
                                                                    dict) else None
        rows.append(
            f"<tr><td><code>{_e(name)}</code></td><td>{_e(c.get('kind', ''))}</td>"
            f"<td><code>{_e(c.get('type', ''))}</code></td>"
            f"<td><span class='badge src-{css}'>{_e(source)}</span></td>"
            f"<td>{_e(c.get('evidence', ''))}</td><td>{'✓' if name in scope else ''}</td>"
            f"<td>{_e(where) if where else ''}</td></tr>")
    if not rows:
        return "<p class='muted'>no classification in this report</p>"
    return ("<table><tr><th>name</th><th>kind</th><th>PDDL type</th><th>source</th>"
            "<th>evidence</th><th>in scope</th><th>ends at</th></tr>"
            + "".join(rows) + "</table>")


def _plan(report: dict[str, Any]) -> str:
    plan = report.get("plan")
    explanations = report.get("plan_explanations") or []
    facts = (f"<p>source <b>{_e(report.get('plan_source') or '-')}</b>, planner status "
             f"<b>{_e(report.get('planner_status') or '-')}</b>, cost "
             f"<b>{_e(report.get('plan_cost'))}</b></p>")
    notes = "".join(f"<li>{_e(n)}</li>" for n in report.get("planning_notes") or [])
    if notes:
        facts += f"<ul>{notes}</ul>"
    if plan is None:
        return facts + "<p class='muted'>no plan: the run was not aborted</p>"
    if not plan:
        return facts + "<p class='muted'>the empty plan: nothing to clean up</p>"
    items = []
    for i, action in enumerate(plan):
        if isinstance(action, (list, tuple)) and len(action) == 2:
            name, args = action[0], action[1] if isinstance(action[1], list) else [action[1]]
            text = " ".join([str(name), *map(str, args)])
        else:
            text = str(action)
        why = explanations[i] if i < len(explanations) else None
        items.append(f"<li><code>({_e(text)})</code>"
                     + (f"<span class='why'>{_e(why)}</span>" if why else "") + "</li>")
    return facts + f"<ol class='plan'>{''.join(items)}</ol>"


def _problem(report: dict[str, Any]) -> str:
    problem = report.get("problem_pddl")
    if not problem:
        return "<p class='muted'>no problem was mapped (no abort, or a drop)</p>"
    lines = str(problem).count("\n") + 1
    return (f"<details><summary>the PDDL problem the planner was given ({lines} lines, "
            f"domain <code>{_e(report.get('domain', ''))}</code>)</summary>"
            f"<pre>{_e(problem)}</pre></details>")


def _timings(report: dict[str, Any]) -> str:
    timings = {k: _num(v) for k, v in (report.get("timings_ms") or {}).items()}
    if not timings:
        return "<p class='muted'>no timings</p>"
    top = max(timings.values()) or 1.0
    rows = "".join(
        f"<tr><td><code>{_e(k)}</code></td><td class='num'>{v:,.1f} ms</td>"
        f"<td><span class='bar' style='width:{max(v / top * 300, 1):.0f}px'></span></td>"
        f"<td class='muted'>{_e(TIMING_MEANING.get(k, ''))}</td></tr>"
        for k, v in timings.items())
    return (f"<table><tr><th>what</th><th>time</th><th></th><th>meaning</th></tr>{rows}"
            "</table>")


def _final_state(report: dict[str, Any]) -> str:
    final = report.get("final_state") or {}
    robot = final.get("robot") or {}
    parts = [f"<p>robot at <b>{_e(robot.get('at'))}</b>, left hand "
             f"<b>{_e(robot.get('left') or 'empty')}</b>, right hand "
             f"<b>{_e(robot.get('right') or 'empty')}</b></p>"]
    items = final.get("items") or {}
    scope = set(report.get("scope") or [])
    rows = "".join(
        f"<tr><td><code>{_e(n)}</code></td><td>{_e(s.get('type'))}</td><td>{_e(s.get('at'))}</td>"
        f"<td>{_e(s.get('held_by') or '')}</td><td>{'✓' if n in scope else ''}</td>"
        f"<td class='num'>{_e(_degrees(s.get('temperature')))}</td></tr>"
        for n, s in sorted(items.items()) if isinstance(s, dict))
    parts.append("<table><tr><th>item</th><th>type</th><th>at</th><th>held by</th>"
                 f"<th>in scope</th><th>temperature</th></tr>{rows}</table>")
    fixtures = final.get("fixtures") or {}
    rows = "".join(
        f"<tr><td><code>{_e(n)}</code></td><td>{_e(_yes_no(s.get('open')))}</td>"
        f"<td>{_e(_yes_no(s.get('on')))}</td></tr>"
        for n, s in sorted(fixtures.items()) if isinstance(s, dict))
    parts.append("<h3>fixtures</h3><table><tr><th>fixture</th><th>open</th><th>on</th></tr>"
                 f"{rows}</table>")
    return "".join(parts)


def _degrees(value: Any) -> str:
    """An item's reported temperature (only warmed items have one)."""
    return f"{value:g} °C" if isinstance(value, int | float) else ""


def _yes_no(value: Any) -> str:
    return "-" if value is None else ("yes" if value else "no")


# ---------------------------------------------------------------- pictures

def _data_uri(path: Path) -> str:
    mime = {"png": "image/png", "svg": "image/svg+xml"}[path.suffix.lower().lstrip(".")]
    return f"data:{mime};base64,{base64.b64encode(path.read_bytes()).decode('ascii')}"


def tree_pictures(pictures: Path) -> list[tuple[str, Path]]:
    """(label, file) per tree snapshot in a --snapshots folder, in order; SVG
    preferred (small, sharp), PNG where there is no SVG."""
    found: dict[str, Path] = {}
    for path in sorted(pictures.glob("[0-9][0-9]-*")):
        if path.suffix not in (".svg", ".png"):
            continue
        if path.stem not in found or path.suffix == ".svg":
            found[path.stem] = path
    return [(stem[3:].replace("-", " "), path) for stem, path in sorted(found.items())]


def _camera_section(pictures: Path | None) -> str:
    if pictures is None:
        return ("<p class='muted'>no pictures: run with <code>--snapshots DIR</code> and pass "
                "<code>--snapshots DIR</code> here</p>")
    shots = [("kitchen-start.png", "at the start"), ("kitchen-abort.png", "when the abort landed"),
             ("kitchen-end.png", "at the end")]
    figures = [f"<figure><img alt='kitchen {_e(caption)}' src='{_data_uri(pictures / name)}'>"
               f"<figcaption>{_e(caption)} (<code>{_e(name)}</code>)</figcaption></figure>"
               for name, caption in shots if (pictures / name).is_file()]
    if not figures:
        return f"<p class='muted'>no camera pictures in {_e(pictures.name)}</p>"
    return f"<div class='pictures'>{''.join(figures)}</div>"


def _tree_section(pictures: Path | None) -> str:
    if pictures is None:
        return ""
    found = tree_pictures(pictures)
    if not found:
        return ("<p class='muted'>no tree pictures (Graphviz's <code>dot</code> draws them)</p>")
    opened = next((i for i, (label, _) in enumerate(found) if label == "cleanup inserted"),
                  len(found) - 1)
    blocks = []
    for i, (label, path) in enumerate(found):
        blocks.append(f"<details class='tree'{' open' if i == opened else ''}>"
                      f"<summary>tree at {_e(label)} <span class='muted'>({_e(path.name)})"
                      f"</span></summary><img alt='behaviour tree at {_e(label)}' "
                      f"src='{_data_uri(path)}'></details>")
    return "".join(blocks)


# ---------------------------------------------------------------- page

def render_html(report: dict[str, Any], pictures: Path | None = None) -> str:
    """The whole page as a string (see the module docstring)."""
    title = f"run {report.get('recipe', '?')}: {report.get('outcome', '?')}"
    log = "\n".join(str(line) for line in report.get("log") or [])
    sections: Iterable[str] = (
        f"<h1>{_e(title)}</h1>",
        f"<p class='sub'>kitchen abort executive · scene {_e(report.get('scene', '?'))} · "
        f"{_e(report.get('ticks', '?'))} ticks</p>",
        _verdict(report),
        _facts(report),
        "<h2 id='timeline'>Timeline</h2>",
        "<p class='muted'>behaviour phases per tick; the red line is the abort request, ▼ marks "
        "the moments a tree snapshot was taken; hover a bar for its ticks</p>",
        f"<div class='timeline'>{timeline_svg(report)}</div>",
        _legend(report),
        "<h2 id='steps'>Steps</h2>", _steps_table(report),
        "<h2 id='lifecycle'>Lifecycle of the interruption</h2>", _lifecycle(report),
        "<h2 id='before-after'>Before and after</h2>", _camera_section(pictures),
        "<h2 id='classification'>How each object was typed</h2>",
        "<p class='muted'>simulator properties first, then the ontology, then a conservative "
        "default; the scope is what the cleanup had to make safe</p>",
        _classification(report),
        "<h2 id='problem'>The mapped problem</h2>", _problem(report),
        "<h2 id='plan'>The plan</h2>", _plan(report),
        "<h2 id='tree'>The behaviour tree</h2>", _tree_section(pictures),
        "<h2 id='timings'>Timings</h2>", _timings(report),
        "<h2 id='final'>Final state (read back from the simulation)</h2>", _final_state(report),
        "<h2 id='log'>Log</h2>",
        f"<details><summary>{len(report.get('log') or [])} lines</summary><pre>{_e(log)}</pre>"
        "</details>",
    )
    csp = ("default-src 'none'; img-src data:; style-src 'unsafe-inline'; "
           "base-uri 'none'; form-action 'none'")
    return ("<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
            f"<meta http-equiv='Content-Security-Policy' content=\"{csp}\">"
            "<meta name='viewport' content='width=device-width, initial-scale=1'>"
            f"<title>{_e(title)}</title><style>{CSS}</style></head><body>\n"
            + "\n".join(sections) + "\n</body></html>\n")


def write_html(report: dict[str, Any], path: Path, pictures: Path | None = None) -> Path:
    """Write the run page for `report` to `path`; pictures from a --snapshots folder."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(render_html(report, Path(pictures) if pictures is not None else None),
                    encoding="utf-8")
    return path


def main_report(report_json: Path, html: Path, pictures: Path | None = None) -> int:
    """`python -m executive report REPORT.json --html OUT [--snapshots DIR]`.

    Bad input raises InputError (`path:line: message`, exit 2 in the CLI)."""
    report_json = Path(report_json)
    try:
        text = report_json.read_text(encoding="utf-8")
    except OSError as err:
        raise InputError([f"{report_json}:1: cannot read the report: "
                          f"{err.strerror or err}"]) from err
    except UnicodeDecodeError as err:
        raise InputError([f"{report_json}:1: not UTF-8 text: {err.reason}"]) from err
    try:
        report = json.loads(text)
    except json.JSONDecodeError as err:
        raise InputError([f"{report_json}:{err.lineno}: not a JSON run report: {err.msg}"]
                         ) from err
    if not isinstance(report, dict):
        raise InputError([f"{report_json}:1: a run report is a JSON object, "
                          f"found {type(report).__name__}"])
    if pictures is not None and not Path(pictures).is_dir():
        raise InputError([f"{pictures}:1: --snapshots wants the folder a run wrote with "
                          "--snapshots DIR"])
    out = write_html(report, Path(html), pictures)
    print(f"wrote {out}")
    return EXIT_OK
