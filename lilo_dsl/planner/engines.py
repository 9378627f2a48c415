"""Programs written by real constrained-decoding engines held to an exported grammar.

A character-level vocabulary (printable ASCII, tab, newline, and an end token) stands in for a
model: at each step the engine's mask says which characters may come next, and one is drawn
uniformly among them. What the engine lets through is what a model held to the grammar could write.
After ``soft_chars`` characters the end is taken as soon as the engine allows it, a comment is ended,
and blanks, `#` and the characters that open more (`{ [ | - ,`) are no longer drawn while anything else
is allowed, so that every draw ends; a draw still unfinished after ``hard_chars`` is returned as None.

Engines: ``llguidance`` (``grammar_from("lark" | "gbnf", …)``) and ``xgrammar`` (``Grammar.from_lark``,
``Grammar.from_ebnf``). Both are optional imports, loaded only here.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from typing import Any

VOCAB = [chr(c) for c in range(32, 127)] + ["\t", "\n"]
EOS = len(VOCAB)
_BLANKS = frozenset(i for i, ch in enumerate(VOCAB) if ch in " \t\n#")
_OPENERS = frozenset(i for i, ch in enumerate(VOCAB) if ch in "{[|-,")
_NEWLINE = VOCAB.index("\n")


def _bits(mask: bytes, n: int) -> list[int]:
    """Token ids set in a little-endian bitmask (32-bit words, as both engines write them)."""
    word = int.from_bytes(mask, "little")
    out = []
    while word:
        low = word & -word
        i = low.bit_length() - 1
        if i >= n:
            break
        out.append(i)
        word ^= low
    return out


class _CharTokenizer:
    """The character vocabulary in the shape llguidance's TokenizerWrapper reads."""

    def __init__(self) -> None:
        self.tokens = [ch.encode() for ch in VOCAB] + [b"<eos>"]
        self.eos_token_id = EOS
        self.bos_token_id = None
        self.special_token_ids = [EOS]

    def __call__(self, s: bytes) -> list[int]:
        return [VOCAB.index(chr(b)) for b in s if chr(b) in VOCAB]


class Llguidance:
    """A grammar in llguidance; ``fmt`` is ``lark`` or ``gbnf``."""

    def __init__(self, fmt: str, text: str) -> None:
        import llguidance

        self._ll = llguidance
        self.tokenizer = llguidance.LLTokenizer(llguidance.TokenizerWrapper(_CharTokenizer()))
        self.grammar = llguidance.grammar_from("lark" if fmt == "lark" else "gbnf", text)
        error = llguidance.LLMatcher.validate_grammar(self.grammar, self.tokenizer)
        if error:
            raise ValueError(f"llguidance rejects the {fmt} grammar: {error}")
        self._fresh: Any = None

    def start(self) -> tuple[Callable[[], list[int]], Callable[[int], None]]:
        if self._fresh is None:
            self._fresh = self._ll.LLMatcher(self.tokenizer, self.grammar, log_level=0)
        m = self._fresh.deep_copy()

        def allowed() -> list[int]:
            if m.is_error():
                raise RuntimeError(m.get_error())
            return _bits(m.compute_bitmask(), EOS + 1)

        def consume(token: int) -> None:
            if not m.consume_token(token):
                raise RuntimeError(f"llguidance refused a token it allowed: {m.get_error()}")

        return allowed, consume


class Xgrammar:
    """A grammar in XGrammar; ``fmt`` is ``lark`` (``from_lark``) or ``gbnf`` (``from_ebnf``)."""

    def __init__(self, fmt: str, text: str) -> None:
        import xgrammar as xgr

        self._xgr = xgr
        info = xgr.TokenizerInfo(
            [*VOCAB, "<eos>"], vocab_type=xgr.VocabType.RAW, vocab_size=EOS + 1, stop_token_ids=[EOS]
        )
        grammar = xgr.Grammar.from_lark(text) if fmt == "lark" else xgr.Grammar.from_ebnf(text)
        self.compiled = xgr.GrammarCompiler(info, max_threads=1).compile_grammar(grammar)

    def start(self) -> tuple[Callable[[], list[int]], Callable[[int], None]]:
        xgr = self._xgr
        m = xgr.GrammarMatcher(self.compiled)
        mask = xgr.allocate_token_bitmask(1, EOS + 1)

        def allowed() -> list[int]:
            m.fill_next_token_bitmask(mask)
            return _bits(mask[0].numpy().tobytes(), EOS + 1)

        def consume(token: int) -> None:
            if not m.accept_token(token):
                raise RuntimeError("XGrammar refused a token it allowed")

        return allowed, consume


def accepts(loaded: Llguidance | Xgrammar, text: str) -> bool:
    """Whether the engine lets ``text`` through, character by character, and then allows the end."""
    allowed, consume = loaded.start()
    for ch in text:
        if ch not in VOCAB:
            return False
        token = VOCAB.index(ch)
        if token not in allowed():
            return False
        consume(token)
    return EOS in allowed()


def engine(name: str, fmt: str, text: str) -> Llguidance | Xgrammar:
    """The grammar ``text`` (format ``lark`` or ``gbnf``) loaded in engine ``llguidance`` or ``xgrammar``."""
    if name == "llguidance":
        return Llguidance(fmt, text)
    if name == "xgrammar":
        return Xgrammar(fmt, text)
    raise ValueError(f"unknown engine {name!r}")


def sample(
    loaded: Llguidance | Xgrammar, seed: int, *, soft_chars: int = 120, hard_chars: int = 3000
) -> str | None:
    """One program drawn character by character under the engine's mask (module docstring)."""
    rng = random.Random(seed)
    allowed, consume = loaded.start()
    out: list[str] = []
    while len(out) < hard_chars:
        ids = allowed()
        if not ids:
            raise RuntimeError(f"the engine allows nothing after {''.join(out)!r}")
        if len(out) >= soft_chars:
            if EOS in ids:
                return "".join(out)
            if _NEWLINE in ids and len(ids) > len(VOCAB) // 2:  # inside a comment: end it
                ids = [_NEWLINE]
            ids = [i for i in ids if i not in _BLANKS] or ids
            ids = [i for i in ids if i not in _OPENERS] or ids
        token = rng.choice(ids)
        if token == EOS:
            return "".join(out)
        consume(token)
        out.append(VOCAB[token])
    return None
