"""How often ``repair`` turns a broken task program back into the program that was meant.

The corpus: every simulation task in ``tasks/`` (T1-T21, from ``tasks/benchmark.yaml``), mutated in the
ways planners break programs: a misspelt skill or object name, a missing or an extra comma or
parenthesis, a wrong number of object arguments, a missing ``pick`` before its ``place``, and ``=>``
for ``->``. Each mutant has exactly one mutation and fails ``lilo check`` (a mutation that happens to
give another valid program, such as ``black_bowl_1`` misspelt as ``black_bowl_2``, is drawn again).

A mutant is *repaired* when ``repair`` returns a program that checks clean; it *means what the
original meant* when its AST equals the original's (spans and comments aside).

With ``--replies [PATH]`` it reads a corpus of planner replies instead (default
``benchmarks/replies.yaml``: a YAML ``replies:`` list of ``{id, kind, scene, reply, intended}``; ``intended``
is the program the reply means, or null when the reply is ambiguous and must stay broken). Each reply goes
through ``read_reply`` (extract, then repair) against ``tasks/scenes/<scene>.yaml``, and ends *intended*
(checks clean and means the intended program: the same steps with the same resolved objects, parameters
and options, and the same goal), *clean but different* (checks clean, means something else: the failure
that matters), or *broken* (does not check clean). A null ``intended`` counts as intended when broken.

    .venv/bin/python benchmarks/bench_repair.py [--per-type N] [--seed S] [--json] [--show K]
    .venv/bin/python benchmarks/bench_repair.py --replies [PATH] [--json] [--show K]
"""

from __future__ import annotations

import argparse
import json
import random
import re
import string
import sys
import time
from collections.abc import Callable
from pathlib import Path

import yaml

from lilo_dsl.parser import RESERVED, parse
from lilo_dsl.planner.repair import repair
from lilo_dsl.worlds import Worlds

ROOT = Path(__file__).resolve().parent.parent
_TOKEN = re.compile(r'#[^\n]*|"(?:[^"\\\n]|\\.)*"|->|[A-Za-z_][A-Za-z0-9_]*|\S')
Token = tuple[str, int, int]


def tokens(text: str) -> list[Token]:
    """(text, start, end) of each token outside comments and strings."""
    return [(m.group(), m.start(), m.end()) for m in _TOKEN.finditer(text) if m.group()[0] not in '#"']


def misspell(name: str, rng: random.Random) -> str:
    """One random edit: delete, insert, substitute or swap a character (never the first one away)."""
    alphabet = string.ascii_lowercase + "_"
    i = rng.randrange(1, len(name)) if len(name) > 1 else 0
    op = rng.choice(["delete", "insert", "substitute", "swap"])
    if op == "delete" and len(name) > 2:
        return name[:i] + name[i + 1 :]
    if op == "swap" and i < len(name) - 1 and name[i] != name[i + 1]:
        return name[:i] + name[i + 1] + name[i] + name[i + 2 :]
    if op == "substitute":
        return name[:i] + rng.choice([c for c in alphabet if c != name[i]]) + name[i + 1 :]
    return name[:i] + rng.choice(alphabet) + name[i:]


def _calls(toks: list[Token]) -> list[int]:
    """Indices of the tokens that name a step's skill: a name before `(`, not a goal atom or `budget`."""
    goal_words = ("goal", "and", "or", "not", "(")
    return [
        i
        for i, (t, _, _) in enumerate(toks)
        if t not in RESERVED
        and re.fullmatch(r"[A-Za-z_]\w*", t)
        and i + 1 < len(toks)
        and toks[i + 1][0] == "("
        and (i == 0 or toks[i - 1][0] not in goal_words)
    ]


def _splice(text: str, start: int, end: int, new: str) -> str:
    return text[:start] + new + text[end:]


def m_skill(text: str, toks: list[Token], rng: random.Random) -> str | None:
    i = rng.choice(_calls(toks))
    t, s, e = toks[i]
    return _splice(text, s, e, misspell(t, rng))


def m_object(text: str, toks: list[Token], rng: random.Random) -> str | None:
    args = [j for c in _calls(toks) for j in range(c + 2, len(toks)) if _arg_of(toks, c, j)]
    j = rng.choice(args)
    t, s, e = toks[j]
    return _splice(text, s, e, misspell(t, rng))


def _arg_of(toks: list[Token], call: int, j: int) -> bool:
    depth = 0
    for k in range(call + 1, j):
        depth += {"(": 1, ")": -1}.get(toks[k][0], 0)
        if depth == 0:
            return False
    return depth == 1 and toks[j - 1][0] in ("(", ",") and toks[j + 1][0] in (",", ")")


def _pick(toks: list[Token], rng: random.Random, what: Callable[[str], bool]) -> Token:
    """A random token of the chain (after the headers) that ``what`` accepts."""
    first = _calls(toks)[0]
    return rng.choice([t for t in toks[first:] if what(t[0])])


def m_missing_comma(text: str, toks: list[Token], rng: random.Random) -> str | None:
    _, s, e = _pick(toks, rng, lambda t: t == ",")
    return _splice(text, s, e, " ")


def m_extra_comma(text: str, toks: list[Token], rng: random.Random) -> str | None:
    _, s, _ = _pick(toks, rng, lambda t: t in (",", ")"))
    return _splice(text, s, s, ",")


def m_missing_paren(text: str, toks: list[Token], rng: random.Random) -> str | None:
    _, s, e = _pick(toks, rng, lambda t: t in ("(", ")"))
    return _splice(text, s, e, "")


def m_extra_paren(text: str, toks: list[Token], rng: random.Random) -> str | None:
    t, s, _ = _pick(toks, rng, lambda t: t in ("(", ")"))
    return _splice(text, s, s, t)


def m_arity(text: str, toks: list[Token], rng: random.Random) -> str | None:
    c = rng.choice(_calls(toks))
    args = [j for j in range(c + 2, len(toks)) if _arg_of(toks, c, j)]
    if not args:
        return None
    j = rng.choice(args)
    t, s, e = toks[j]
    if rng.random() < 0.5:
        return _splice(text, e, e, f", {t}")
    if toks[j - 1][0] == ",":
        return _splice(text, toks[j - 1][1], e, "")
    if toks[j + 1][0] == ",":
        return _splice(text, s, toks[j + 2][1], "")
    return _splice(text, s, e, "")


def m_missing_pick(text: str, toks: list[Token], rng: random.Random) -> str | None:
    picks = [c for c in _calls(toks) if toks[c][0] == "pick"]
    c = rng.choice(picks)
    close = next(k for k in range(c, len(toks)) if toks[k][0] == ")")
    if close + 1 < len(toks) and toks[close + 1][0] == "->":
        nxt = toks[close + 2][1]
        return _splice(text, toks[c][1], nxt, "")
    return None


def m_arrow(text: str, toks: list[Token], rng: random.Random) -> str | None:
    _, s, e = _pick(toks, rng, lambda t: t == "->")
    return _splice(text, s, e, "=>")


MUTATIONS: dict[str, Callable[[str, list[Token], random.Random], str | None]] = {
    "misspelt skill": m_skill,
    "misspelt object": m_object,
    "missing comma": m_missing_comma,
    "extra comma": m_extra_comma,
    "missing paren": m_missing_paren,
    "extra paren": m_extra_paren,
    "wrong arity": m_arity,
    "missing pick": m_missing_pick,
    "=> for ->": m_arrow,
}


def task_files() -> list[Path]:
    """The simulation tasks listed in ``tasks/benchmark.yaml``."""
    bench = yaml.safe_load((ROOT / "tasks" / "benchmark.yaml").read_text(encoding="utf-8"))
    return [ROOT / "tasks" / t["file"] for t in bench["tasks"].values()]


def corpus(per_type: int, seed: int) -> list[tuple[str, Path, str, str]]:
    """(mutation, task file, original text, mutant) for ``per_type`` mutants of each kind per task."""
    rng = random.Random(seed)
    worlds = Worlds()
    from lilo_dsl.check import check_text

    out = []
    for path in task_files():
        original = path.read_text(encoding="utf-8")
        toks = tokens(original)
        for kind, mutate in MUTATIONS.items():
            made = 0
            for _ in range(50 * per_type):
                if made == per_type:
                    break
                mutant = mutate(original, toks, rng)
                if mutant is None or mutant == original:
                    continue
                if check_text(mutant, str(path), worlds=worlds, base_dir=path.parent).ok:
                    continue
                out.append((kind, path, original, mutant))
                made += 1
    return out


def meaning(text: str, scene: Path, worlds: Worlds) -> tuple[object, ...] | None:
    """What a program does, names resolved: its plan's steps (skill, objects, parameters, options, groups,
    alternatives), its structure and its goal; None when it does not check clean."""
    from lilo_dsl.check import check_text

    result = check_text(text, worlds=worlds, scene_path=scene)
    if not result.ok or result.plan is None:
        return None
    plan = result.plan
    steps = tuple(
        (
            s.skill,
            s.objects,
            tuple(sorted(s.params.items())),
            s.retries,
            s.on_fail,
            s.timeout_s,
            s.groups,
            s.alternative,
        )
        for s in plan.steps
    )
    goal = None
    if plan.goal is not None and result.scene is not None:
        goal = _resolved_goal(plan.goal, result.scene)
    return steps, _shape(plan.root), goal, plan.budget


def _shape(node: object) -> object:
    """A plan node's structure without its spans."""
    from lilo_dsl.plan import AltNode, GroupNode, SeqNode, StepNode

    if isinstance(node, StepNode):
        return node.index
    if isinstance(node, SeqNode):
        return ("seq", tuple(_shape(i) for i in node.items))
    if isinstance(node, AltNode):
        return ("alt", tuple(_shape(c) for c in node.choices))
    assert isinstance(node, GroupNode)
    return ("group", node.retries, _shape(node.body))


def _resolved_goal(cond: object, scene: object) -> object:
    from lilo_dsl import ast

    cats = scene.by_category()  # type: ignore[attr-defined]

    def name(n: str) -> str:
        return n if n in scene.objects or len(cats.get(n, [])) != 1 else cats[n][0]  # type: ignore[attr-defined]

    if isinstance(cond, ast.Atom):
        return (cond.predicate.name, tuple(name(a.name) for a in cond.args))
    if isinstance(cond, ast.Not):
        return ("not", _resolved_goal(cond.operand, scene))
    assert isinstance(cond, ast.And | ast.Or)
    return (cond.kind, tuple(_resolved_goal(c, scene) for c in cond.operands))


def replies_bench(path: Path, as_json: bool, show: int) -> int:
    """Read every reply of the corpus at ``path``, print intended / clean-but-different / broken."""
    from lilo_dsl.planner.read import read_reply

    data = yaml.safe_load(path.read_text(encoding="utf-8"))
    items = data["replies"]
    worlds = Worlds()
    t0 = time.perf_counter()
    per: dict[str, list[int]] = {}
    outcomes = []
    for item in items:
        scene = ROOT / "tasks" / "scenes" / f"{item['scene']}.yaml"
        result = read_reply(item["reply"], scene=scene, worlds=worlds)
        got = meaning(result.text, scene, worlds) if result.ok else None
        if item["intended"] is None:
            outcome = "broken" if got is None else "clean but different"
            outcome = "intended" if outcome == "broken" else outcome
        else:
            want = meaning(item["intended"], scene, worlds)
            if want is None:
                raise SystemExit(f"bench_repair: the intended program of `{item['id']}` does not check clean")
            outcome = "broken" if got is None else "intended" if got == want else "clean but different"
        row = per.setdefault(item["kind"], [0, 0, 0, 0])
        row[0] += 1
        row[1 + ("intended", "clean but different", "broken").index(outcome)] += 1
        outcomes.append((item, outcome, result))
    total = [sum(r[i] for r in per.values()) for i in range(4)]
    elapsed = time.perf_counter() - t0
    if as_json:
        keys = ("replies", "intended", "clean_but_different", "broken")
        print(
            json.dumps(
                {
                    **dict(zip(keys, total, strict=True)),
                    "by_kind": {k: dict(zip(keys, v, strict=True)) for k, v in per.items()},
                    "seconds": round(elapsed, 2),
                },
                indent=2,
            )
        )
    else:
        print(f"{'kind':<12} {'replies':>7} {'intended':>9} {'clean≠':>7} {'broken':>7}")
        for k, (n, i, c, b) in per.items():
            print(f"{k:<12} {n:>7} {i:>9} {c:>7} {b:>7}")
        n, i, c, b = total
        share = 100 * i / max(n, 1)
        print(f"{'all':<12} {n:>7} {i:>9} {c:>7} {b:>7}   intended {share:.1f}%  [{elapsed:.1f} s]")
        shown = 0
        for item, outcome, result in outcomes:
            if outcome == "intended" or shown >= show:
                continue
            shown += 1
            left = "; ".join(f"{d.code} {d.message}" for d in result.diagnostics if d.is_error)
            print(f"\n--- {item['id']} ({outcome}): {left}\n{item['reply']}\n=> {result.text}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Build the corpus, repair every mutant, print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument(
        "--replies",
        nargs="?",
        const=str(ROOT / "benchmarks" / "replies.yaml"),
        metavar="PATH",
        help="read a corpus of planner replies instead (default benchmarks/replies.yaml)",
    )
    ap.add_argument("--per-type", type=int, default=3, help="mutants of each kind per task (default 3)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true", help="print the figures as JSON")
    ap.add_argument("--show", type=int, default=0, help="print this many failures")
    args = ap.parse_args(argv)
    if args.replies is not None:
        return replies_bench(Path(args.replies), args.json, args.show)
    t0 = time.perf_counter()
    items = corpus(args.per_type, args.seed)
    worlds = Worlds()
    per: dict[str, list[int]] = {k: [0, 0, 0] for k in MUTATIONS}
    failures = []
    for kind, path, original, mutant in items:
        result = repair(mutant, base_dir=path.parent, file=str(path), worlds=worlds)
        clean = result.ok
        same = clean and parse(result.text).program == parse(original).program
        row = per[kind]
        row[0] += 1
        row[1] += clean
        row[2] += same
        if not same:
            failures.append((kind, path.name, mutant, result))
    total = [sum(r[i] for r in per.values()) for i in range(3)]
    elapsed = time.perf_counter() - t0
    if args.json:
        print(
            json.dumps(
                {
                    "mutants": total[0],
                    "clean": total[1],
                    "same_meaning": total[2],
                    "by_kind": {
                        k: dict(zip(("mutants", "clean", "same_meaning"), v, strict=True))
                        for k, v in per.items()
                    },
                    "seconds": round(elapsed, 2),
                },
                indent=2,
            )
        )
    else:
        print(f"{'mutation':<18} {'mutants':>7} {'clean':>7} {'same meaning':>13}")
        for k, (n, c, s) in per.items():
            print(f"{k:<18} {n:>7} {c:>7} {s:>7} ({100 * s / max(n, 1):5.1f}%)")
        n, c, s = total
        print(f"{'all':<18} {n:>7} {c:>7} {s:>7} ({100 * s / max(n, 1):5.1f}%)   [{elapsed:.1f} s]")
        for kind, name, mutant, result in failures[: args.show]:
            left = "; ".join(f"{d.code} {d.message}" for d in result.diagnostics if d.is_error)
            print(f"\n--- {kind} in {name}: {left or 'checks clean, but means something else'}")
            print(mutant)
    return 0


if __name__ == "__main__":
    sys.exit(main())
