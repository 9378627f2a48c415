"""The report's two drawings as inline SVG: the timeline of executions (one column per execution, one row
per step, the decisions drawn between them) and the time each step took."""

from __future__ import annotations

from html import escape
from typing import Any

OUTCOME_COLOUR = {"success": "#2e9e4f", "failure": "#d23c3c", "skipped": "#9a9a9a"}
DECISION_COLOUR = {
    "next": "#b8b8b8",
    "done": "#2e9e4f",
    "retry": "#e0a100",
    "backtrack": "#e8671c",
    "skip": "#8a8a8a",
    "fallback": "#2b6fd6",
    "restart": "#8a3fd1",
    "abort": "#d23c3c",
}
LEFT_PX = 64
TOP_PX = 44
ROW_PX = 20


def seconds(t_s: float) -> str:
    """A duration for people: ``12.34 s``, or ``3.2 ms`` under a second."""
    return f"{t_s:.2f} s" if t_s >= 1.0 or t_s == 0.0 else f"{t_s * 1000:.1f} ms"


def _x(index: int, cell: float) -> float:
    return LEFT_PX + (index + 0.5) * cell


def _y(step: int) -> float:
    return TOP_PX + (step - 0.5) * ROW_PX


def timeline_svg(events: list[dict[str, Any]], steps: int) -> str:
    """Executions left to right, steps top to bottom; a line from each execution to the next, coloured
    and labelled by the decision taken (retry, backtrack, restart, fallback, skip); abort and done at
    the end. Each execution's tooltip says what happened."""
    n = len(events)
    cell = max(12.0, min(30.0, 900.0 / max(n, 1)))
    width = LEFT_PX + n * cell + 60
    height = TOP_PX + steps * ROW_PX + 34
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" class="timeline" width="{width:.0f}" height="{height}"'
        f' viewBox="0 0 {width:.0f} {height}" role="img" aria-label="timeline of executions">',
        '<defs><marker id="arrow" viewBox="0 0 8 8" refX="7" refY="4" markerWidth="6" markerHeight="6"'
        ' orient="auto-start-reverse"><path d="M0,0 L8,4 L0,8 z" fill="context-stroke"/></marker></defs>',
    ]
    for step in range(1, steps + 1):
        y = _y(step)
        shade = "#f6f6f6" if step % 2 else "#ffffff"
        out.append(
            f'<rect x="{LEFT_PX}" y="{y - ROW_PX / 2}" width="{n * cell}" height="{ROW_PX}" fill="{shade}"/>'
        )
        out.append(f'<text x="{LEFT_PX - 8}" y="{y + 4}" text-anchor="end" class="axis">step {step}</text>')
    for i in range(0, n, max(1, n // 12)):
        out.append(f'<text x="{_x(i, cell)}" y="14" text-anchor="middle" class="axis">{i + 1}</text>')
    for i, e in enumerate(events[:-1]):
        nxt = events[i + 1]
        x0, y0, x1, y1 = _x(i, cell), _y(e["step"]), _x(i + 1, cell), _y(nxt["step"])
        decision = e["decision"]
        colour = DECISION_COLOUR[decision]
        dash = ' stroke-dasharray="4 3"' if decision == "skip" else ""
        wide = 1.2 if decision == "next" else 2.4
        if decision == "retry" and e["step"] == nxt["step"]:
            path = f"M{x0},{y0 - 6} C{x0 + cell * 0.2},{y0 - 20} {x1 - cell * 0.2},{y1 - 20} {x1},{y1 - 6}"
        else:
            path = f"M{x0},{y0} L{x1},{y1}"
        marker = "" if decision == "next" else ' marker-end="url(#arrow)"'
        out.append(
            f'<path d="{path}" fill="none" stroke="{colour}" stroke-width="{wide}"{dash}{marker}'
            f' class="decision {decision}"/>'
        )
        if decision not in ("next", "done"):
            # A retry's label sits over its loop; another's left of the execution it leaves.
            if decision == "retry" and e["step"] == nxt["step"]:
                lx, ly, anchor = (x0 + x1) / 2, y0 - 19, "middle"
            else:
                lx, ly, anchor = x0 - 7, y0 + 4, "end"
            out.append(
                f'<text x="{lx:.1f}" y="{ly:.1f}" text-anchor="{anchor}" class="label"'
                f' fill="{colour}">{decision}</text>'
            )
    for i, e in enumerate(events):
        x, y = _x(i, cell), _y(e["step"])
        tip = escape(
            f"#{i + 1} step {e['step']} {e['call']} (execution {e['execution']}): {e['outcome']}"
            + (f" [{e.get('failure')}]" if e.get("failure") else "")
            + f", {e['decision']}"
            + (f" to step {e['goto']}" if e.get("goto") is not None else "")
            + (f"; {e.get('message')}" if e.get("message") else "")
        )
        r = min(cell, ROW_PX) * 0.36
        out.append(
            f'<circle cx="{x}" cy="{y}" r="{r:.1f}" fill="{OUTCOME_COLOUR[e["outcome"]]}"'
            f' class="exec {e["outcome"]}">'
            f"<title>{tip}</title></circle>"
        )
    if events:
        last = events[-1]
        x, y = _x(n - 1, cell), _y(last["step"])
        if last["decision"] == "abort":
            out.append(
                f'<text x="{x + cell * 0.6}" y="{y + 5}" class="end abort" fill="#d23c3c">✗ abort</text>'
            )
        elif last["decision"] == "done":
            out.append(
                f'<text x="{x + cell * 0.6}" y="{y + 5}" class="end done" fill="#2e9e4f">✓ done</text>'
            )
    out.append(f'<text x="{LEFT_PX}" y="{height - 8}" class="axis">execution →</text>')
    out.append("</svg>")
    return "\n".join(out)


def time_bars_svg(per_step: list[tuple[int, str, float, float]]) -> str:
    """One bar per step: the seconds of its successful executions (green) then of its failed ones (red).

    Args:
        per_step: (step, call, success seconds, failure seconds) for each step.
    """
    longest = max((ok + bad for _, _, ok, bad in per_step), default=0.0) or 1.0
    bar_px = 520.0
    height = len(per_step) * ROW_PX + 10
    width = 260 + bar_px + 90
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" class="timebars" width="{width:.0f}" height="{height}">']
    for row, (step, call, ok, bad) in enumerate(per_step):
        y = 5 + row * ROW_PX
        label = escape(f"{step} {call}")
        out.append(f'<text x="250" y="{y + 14}" text-anchor="end" class="axis">{label}</text>')
        w_ok, w_bad = bar_px * ok / longest, bar_px * bad / longest
        out.append(f'<rect x="260" y="{y + 3}" width="{w_ok:.1f}" height="{ROW_PX - 6}" fill="#2e9e4f"/>')
        out.append(
            f'<rect x="{260 + w_ok:.1f}" y="{y + 3}" width="{w_bad:.1f}" height="{ROW_PX - 6}"'
            ' fill="#d23c3c"/>'
        )
        out.append(f'<text x="{266 + w_ok + w_bad:.1f}" y="{y + 14}" class="axis">{seconds(ok + bad)}</text>')
    out.append("</svg>")
    return "\n".join(out)
