"""The run report: one self-contained HTML page (inline CSS and SVG, frames as data URIs) with the run's
result, the program with each step's outcome, the timeline of executions and decisions, where the time
went, the failure messages and frames of the recording."""

from __future__ import annotations

import base64
from dataclasses import dataclass
from html import escape
from typing import Any

from lilo_dsl.parser import parse
from runtime.report.frames import Frame
from runtime.report.load import TraceRecords
from runtime.report.timeline import DECISION_COLOUR, seconds, time_bars_svg, timeline_svg

CSS = """
body{font:14px/1.45 system-ui,-apple-system,"Segoe UI","DejaVu Sans",sans-serif;margin:0;
  color:#1d1d1d;background:#fff}
main{max-width:1180px;margin:0 auto;padding:18px 24px 40px}
h1{font-size:22px;margin:4px 0 2px}
h2{font-size:17px;margin:26px 0 8px;border-bottom:1px solid #ddd;padding-bottom:3px}
.sub{color:#555}
.badge{display:inline-block;padding:1px 9px;border-radius:10px;color:#fff;font-weight:600}
.badge.success{background:#2e9e4f}
.badge.failure{background:#d23c3c}
.facts{display:flex;flex-wrap:wrap;gap:6px 22px;margin:10px 0}
.facts b{font-weight:600}
table{border-collapse:collapse;width:100%}
th,td{text-align:left;padding:3px 8px;border-bottom:1px solid #eee;vertical-align:top}
th{background:#fafafa;font-weight:600}
td.num{text-align:right;font-variant-numeric:tabular-nums}
tr.success td.state{color:#2e9e4f}
tr.failure td.state{color:#d23c3c}
tr.skipped td.state{color:#777}
tr.unreached td{color:#999}
code,pre{font-family:"DejaVu Sans Mono",Menlo,Consolas,monospace;font-size:13px}
pre.program{background:#fbfbfb;border:1px solid #e4e4e4;padding:8px 0;overflow-x:auto}
pre.program .ln{display:inline-block;width:3em;color:#999;text-align:right;margin-right:1em}
pre.program .mark{display:inline-block;min-width:9.5em;margin-left:1.2em;
  font-family:system-ui,sans-serif;font-size:12px}
.mark.success{color:#2e9e4f}
.mark.failure{color:#d23c3c}
.mark.skipped{color:#777}
.mark.unreached{color:#aaa}
svg text.axis{font:11px sans-serif;fill:#555}
svg text.label{font:bold 10px sans-serif;paint-order:stroke;stroke:#fff;stroke-width:3px}
svg text.end{font:bold 12px sans-serif}
.legend span{margin-right:14px;font-size:12px}
.legend i{display:inline-block;width:18px;height:4px;margin-right:4px;vertical-align:middle}
.frames{display:grid;grid-template-columns:repeat(auto-fill,minmax(270px,1fr));gap:10px}
.frames figure{margin:0}
.frames img{width:100%;border:1px solid #ddd}
.frames figcaption{font-size:12px;color:#555}
.scroll{overflow-x:auto}
"""


@dataclass
class StepView:
    """What the report says about one step: where it is, how its executions went."""

    step: int
    call: str
    line: int | None
    executions: int = 0
    failures: int = 0
    outcome: str = "unreached"
    """The last execution's outcome, or ``unreached``."""
    success_s: float = 0.0
    failure_s: float = 0.0


def _steps(records: TraceRecords, program: str | None) -> list[StepView]:
    """Every step of the program (parsed when its text is at hand, else as the trace names them)."""
    views: dict[int, StepView] = {}
    if program is not None:
        parsed = parse(program, records.file)
        if parsed.program is not None:
            from lilo_dsl.fmt import format_call

            for i, call in enumerate(parsed.program.calls(), start=1):
                views[i] = StepView(i, format_call(call), parsed.source.position(call.start)[0])
    for e in records.events:
        v = views.setdefault(e["step"], StepView(e["step"], e["call"], e.get("line") or None))
        v.executions += 1
        v.outcome = e["outcome"]
        took = float(e.get("duration_s", 0.0))
        if e["outcome"] == "success":
            v.success_s += took
        else:
            v.failures += 1
            v.failure_s += took
    total = records.summary["steps"] if records.summary else max(views, default=0)
    for i in range(1, total + 1):
        views.setdefault(i, StepView(i, "(not in the trace)", None))
    return [views[k] for k in sorted(views)]


def _state_words(v: StepView) -> str:
    if v.outcome == "unreached":
        return "not reached"
    after = f" after {v.failures} failure{'s' if v.failures != 1 else ''}" if v.failures else ""
    return {"success": "✓ succeeded", "failure": "✗ failed", "skipped": "skipped"}[v.outcome] + after


def _header(records: TraceRecords) -> str:
    s = records.summary
    title = escape((s or {}).get("task") or records.file)
    if s is None:
        n = len(records.events)
        return (
            f"<h1>{title}</h1><p><span class='badge failure'>incomplete</span> the trace has {n} "
            "execution(s) and no summary line: the run stopped before it finished.</p>"
        )
    goal = {None: "none", True: "holds", False: "does not hold"}[s.get("goal")]
    reason = f" ({escape(s['reason'])}: {escape(s.get('message', ''))})" if s.get("reason") else ""
    facts = [
        ("SR", s.get("sr", "?")),
        ("AP", f"{float(s.get('ap', 0.0)):.3f} ({s['completed']}/{s['steps']})"),
        ("goal", goal),
        ("executions", s.get("executions", len(records.events))),
        ("time", seconds(float(s.get("duration_s", 0.0)))),
        ("seed", s.get("seed", "?")),
        ("world", s.get("world") or "?"),
    ]
    return (
        f"<h1>{title}</h1><div class='sub'>{escape(s.get('file', records.file))} · trace"
        f" {escape(records.file)}</div><p><span class='badge {s['result']}' id='result'>{s['result']}</span>"
        f"{reason}</p><div class='facts'>"
        + "".join(f"<span><b>{k}</b> {escape(str(v))}</span>" for k, v in facts)
        + "</div>"
    )


def _step_table(views: list[StepView]) -> str:
    rows = [
        f"<tr id='step-{v.step}' class='step {v.outcome}'><td class='num'>{v.step}</td>"
        f"<td><code>{escape(v.call)}</code></td><td class='num'>{v.line or ''}</td>"
        f"<td class='num'>{v.executions}</td><td class='num'>{v.failures}</td>"
        f"<td class='state'>{_state_words(v)}</td>"
        f"<td class='num'>{seconds(v.success_s + v.failure_s)}</td></tr>"
        for v in views
    ]
    return (
        "<table class='steps'><tr><th>step</th><th>call</th><th>line</th><th>executions</th><th>failures</th>"
        "<th>outcome</th><th>time</th></tr>" + "".join(rows) + "</table>"
    )


def _program(program: str, views: list[StepView]) -> str:
    by_line: dict[int, list[StepView]] = {}
    for v in views:
        if v.line is not None:
            by_line.setdefault(v.line, []).append(v)
    out = []
    for number, text in enumerate(program.rstrip("\n").split("\n"), start=1):
        marks = "".join(
            f"<span class='mark {v.outcome}'>{v.step}: {_state_words(v)}</span>"
            for v in by_line.get(number, [])
        )
        out.append(f"<span class='ln'>{number}</span>{escape(text)}{marks}")
    return "<pre class='program'>" + "\n".join(out) + "</pre>"


def _failures(events: list[dict[str, Any]]) -> str:
    failed = [(i, e) for i, e in enumerate(events, start=1) if e["outcome"] != "success"]
    if not failed:
        return "<p>No execution failed.</p>"
    rows = []
    for i, e in failed:
        goto = f" → step {e['goto']}" if e.get("goto") is not None else ""
        rows.append(
            f"<tr class='failed-exec'><td class='num'>{i}</td><td class='num'>{e['step']}</td>"
            f"<td><code>{escape(e['call'])}</code></td><td class='num'>{e['execution']}</td>"
            f"<td>{escape(e.get('phase') or '')}</td><td>{escape(e.get('failure') or '')}</td>"
            f"<td>{escape(e.get('message') or '')}</td>"
            f"<td style='color:{DECISION_COLOUR[e['decision']]}'><b>{e['decision']}</b>{goto}</td></tr>"
        )
    return (
        "<table class='failures'><tr><th>#</th><th>step</th><th>call</th><th>execution</th><th>phase</th>"
        "<th>failure</th><th>message</th><th>decision</th></tr>" + "".join(rows) + "</table>"
    )


def _legend() -> str:
    shown = ("next", "retry", "backtrack", "restart", "fallback", "skip", "abort")
    return (
        "<div class='legend'>"
        + "".join(f"<span><i style='background:{DECISION_COLOUR[d]}'></i>{d}</span>" for d in shown)
        + "<span>● success / failure / skipped: green / red / grey</span></div>"
    )


def _time(views: list[StepView], events: list[dict[str, Any]], timings: str | None) -> str:
    ok = sum(v.success_s for v in views)
    bad = sum(v.failure_s for v in views)
    total = ok + bad
    share = f" ({100 * bad / total:.0f}%)" if total > 0 else ""
    slow = max(views, key=lambda v: v.success_s + v.failure_s, default=None)
    words = (
        f"<p>{len(events)} executions took {seconds(total)}: {seconds(ok)} in successful ones and"
        f" {seconds(bad)} in"
        f" failed ones{share}."
        + (
            f" The slowest step is {slow.step} <code>{escape(slow.call)}</code>."
            if slow and total > 0
            else ""
        )
        + "</p>"
    )
    if timings:
        words += f"<p class='timings'>{escape(timings)}</p>"
    bars = time_bars_svg([(v.step, v.call, v.success_s, v.failure_s) for v in views])
    return words + f"<div class='scroll'>{bars}</div>"


def _b64(data: bytes) -> str:
    return base64.b64encode(data).decode("ascii")


def _frames(frames: list[Frame], total: int, source: str) -> str:
    figures = "".join(
        f"<figure><img alt='frame {f.index}' src='data:image/jpeg;base64,{_b64(f.jpeg)}'><figcaption>"
        f"frame {f.index + 1} of {total}, {f.time_s:.1f} s into the recording</figcaption></figure>"
        for f in frames
    )
    return (
        f"<p>{len(frames)} of the {total} frames of <code>{escape(source)}</code> (third-person and wrist"
        f" views, simulated time), evenly spaced.</p><div class='frames'>{figures}</div>"
    )


def render_report(
    records: TraceRecords,
    program: str | None = None,
    *,
    frames: tuple[list[Frame], int, str] | None = None,
    timings: str | None = None,
) -> str:
    """The report's HTML.

    Args:
        records: the trace (events and summary).
        program: the program's text, for the listing and the steps never reached.
        frames: (sampled frames, frame count, recording file) when the run was recorded.
        timings: a line saying where an embodied run's time went (planning, motion, skills).
    """
    views = _steps(records, program)
    steps = max((v.step for v in views), default=0)
    title = escape((records.summary or {}).get("task") or records.file)
    parts = [
        f"<!doctype html><html lang='en'><head><meta charset='utf-8'><title>lilo report: {title}</title>"
        f"<style>{CSS}</style></head><body><main>",
        _header(records),
        "<h2>Steps</h2>",
        _step_table(views),
    ]
    if program is not None:
        parts += ["<h2>Program</h2>", _program(program, views)]
    parts += [
        "<h2>Timeline</h2>",
        _legend(),
        f"<div class='scroll'>{timeline_svg(records.events, steps)}</div>",
        "<h2>Where the time went</h2>",
        _time(views, records.events, timings),
        "<h2>Failures</h2>",
        _failures(records.events),
    ]
    if frames is not None:
        parts += ["<h2>Recording</h2>", _frames(*frames)]
    parts.append("</main></body></html>\n")
    return "\n".join(parts)
