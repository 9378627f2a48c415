"""Random sentences of a grammar model (seeded): what a decoder held to the grammar could write."""

from __future__ import annotations

import random
import re
from typing import Any

from ..parser import RESERVED
from .gmodel import Choice, Expr, GrammarModel, Lit, Ref, Seq

_PRINTABLE = [chr(c) for c in range(32, 127)]


class _Generator:
    def __init__(self, model: GrammarModel, rng: random.Random, max_depth: int, max_repeat: int) -> None:
        self.model = model
        self.rng = rng
        self.max_depth = max_depth
        self.max_repeat = max_repeat
        self.height = self._heights()
        self.out: list[str] = []

    def _heights(self) -> dict[str, int]:
        big = 1 << 20
        h = dict.fromkeys(self.model.rules, big)
        changed = True
        while changed:
            changed = False
            for name, e in self.model.rules.items():
                v = min(big, 1 + self._h(e, h))
                if v < h[name]:
                    h[name] = v
                    changed = True
        return h

    def _h(self, e: Expr, h: dict[str, int]) -> int:
        if isinstance(e, Lit):
            return 0
        if isinstance(e, Ref):
            return 0 if self.model.is_terminal(e.name) else h[e.name]
        if isinstance(e, Seq):
            return max((self._h(i, h) for i in e.items), default=0)
        if isinstance(e, Choice):
            return min(self._h(i, h) for i in e.items)
        return 0 if e.low == 0 else self._h(e.item, h)

    def walk(self, e: Expr, depth: int) -> None:
        deep = depth > self.max_depth
        if isinstance(e, Lit):
            self.out.append(e.text)
        elif isinstance(e, Ref):
            if self.model.is_terminal(e.name):
                self.out.append(self.lexeme(e.name))
            else:
                self.walk(self.model.rules[e.name], depth + 1)
        elif isinstance(e, Seq):
            for item in e.items:
                self.walk(item, depth)
        elif isinstance(e, Choice):
            items = list(e.items)
            if deep:
                best = min(self._h(i, self.height) for i in items)
                items = [i for i in items if self._h(i, self.height) == best]
            self.walk(self.rng.choice(items), depth)
        else:
            high = e.high if e.high is not None else e.low + self.max_repeat
            n = e.low if deep else self.rng.randint(e.low, min(high, e.low + self.max_repeat))
            for _ in range(n):
                self.walk(e.item, depth + 1)

    def lexeme(self, terminal: str) -> str:
        import re._parser as sre  # type: ignore[import-not-found]

        pattern = self.model.terminals[terminal].pattern
        for _ in range(100):
            text = "".join(self._sample(list(sre.parse(pattern))))
            if text not in RESERVED and re.fullmatch(pattern, text):
                return text
        raise RuntimeError(f"cannot sample terminal {terminal}")

    def _sample(self, items: list[Any]) -> list[str]:
        out: list[str] = []
        for op, av in items:
            name = str(op)
            if name == "LITERAL":
                out.append(chr(av))
            elif name == "NOT_LITERAL":
                out.append(self.rng.choice([c for c in _PRINTABLE if ord(c) != av]))
            elif name == "ANY":
                out.append(self.rng.choice(_PRINTABLE))
            elif name == "IN":
                out.append(self.rng.choice(self._class(av)))
            elif name == "SUBPATTERN":
                out.extend(self._sample(list(av[-1])))
            elif name == "BRANCH":
                out.extend(self._sample(list(self.rng.choice(av[1]))))
            elif name == "MAX_REPEAT":
                low, high, body = av
                for _ in range(self.rng.randint(low, min(high, low + 4))):
                    out.extend(self._sample(list(body)))
            else:
                raise RuntimeError(f"cannot sample regex construct {name}")
        return out

    @staticmethod
    def _class(av: list[Any]) -> list[str]:
        chars: set[str] = set()
        negate = False
        for op, v in av:
            name = str(op)
            if name == "NEGATE":
                negate = True
            elif name == "LITERAL":
                chars.add(chr(v))
            elif name == "RANGE":
                chars |= {chr(c) for c in range(v[0], v[1] + 1)}
            elif name == "CATEGORY" and str(v) == "CATEGORY_DIGIT":
                chars |= set("0123456789")
        if negate:
            return [c for c in _PRINTABLE if c not in chars]
        return sorted(chars)


def generate(model: GrammarModel, seed: int, *, max_depth: int = 10, max_repeat: int = 3) -> str:
    """One random sentence of ``model``, its lexemes separated by spaces and the odd newline.

    Args:
        model: the grammar.
        seed: the random seed; the same seed gives the same sentence.
        max_depth: past this rule depth, the shortest way out is taken.
        max_repeat: a repetition adds at most this many items over its minimum.
    """
    rng = random.Random(seed)
    g = _Generator(model, rng, max_depth, max_repeat)
    g.walk(model.rules[model.start], 0)
    seps = [" "] * 8 + ["\n", "\n  "]
    return "".join(lex + (rng.choice(seps) if i < len(g.out) - 1 else "\n") for i, lex in enumerate(g.out))
