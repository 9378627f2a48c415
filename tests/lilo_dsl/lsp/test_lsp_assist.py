"""Completion, hover, definition and symbols answer at any position of any text, whole or half typed,
without raising (the server calls them on every keystroke)."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st
from pygls.workspace import PositionCodec

from lilo_dsl.lsp import assist, navigate
from lilo_dsl.lsp.analysis import Analyzer
from lilo_dsl.lsp.context import context_at
from lilo_dsl.lsp.positions import Positions

ROOT = Path(__file__).resolve().parents[3]
T19 = ROOT / "tasks" / "table_org.lilo"
ANALYZER = Analyzer()
CODEC = PositionCodec()


def _everything_at(text: str, offset: int) -> None:
    doc = ANALYZER.update("file:///x.lilo", T19, text)
    assist.completion(doc, offset)
    assist.hover(doc, offset)
    navigate.definition(ANALYZER, doc, offset, CODEC)
    navigate.symbols(doc, Positions(text, CODEC))


def test_every_prefix_of_t19_answers_at_its_end() -> None:
    text = T19.read_text(encoding="utf-8")
    for end in range(0, len(text), 5):
        _everything_at(text[:end], end)


@settings(max_examples=150, deadline=None)
@given(st.text(alphabet='pick(),-> |{}[]="#\nabgoal_123 retries', max_size=60), st.integers(0, 80))
def test_any_text_answers_at_any_offset(text: str, at: int) -> None:
    _everything_at("scene table_org\n" + text, min(len("scene table_org\n") + at, len(text) + 16))


def test_the_context_tracks_brackets_sections_and_arguments() -> None:
    text = "scene table_org\ngoal in(a, b) and on(c, d)\npick(x) -> place(x, y, relation="
    ctx = context_at(text, len(text))
    assert ctx.section == "chain" and ctx.frame is not None
    assert (ctx.frame.kind, ctx.frame.name, ctx.frame.objects, ctx.frame.keyword) == (
        "call",
        "place",
        2,
        "relation",
    )
    ctx = context_at(text, text.index("on(c") + 3)
    assert (
        ctx.section == "goal" and ctx.frame is not None and (ctx.frame.kind, ctx.frame.name) == ("atom", "on")
    )
    ctx = context_at("budget(attempts=3) pick(", len("budget(attempts=3) pick("))
    assert ctx.section == "chain" and ctx.frame is not None and ctx.frame.kind == "call"
    ctx = context_at("{ pick(a) -> place(a, b) } [", 28)
    assert ctx.frame is not None and (ctx.frame.kind, ctx.frame.name) == ("options", "group")


def test_nothing_is_completed_in_a_comment_or_a_string() -> None:
    for text in ("scene table_org\npick(a) # then ", 'scene table_org\ntask t "a title '):
        doc = ANALYZER.update("file:///y.lilo", T19, text)
        assert assist.completion(doc, len(text)) == []
    text = "scene table_org\n# pick(tomato_sauce_1) -> "
    doc = ANALYZER.update("file:///y.lilo", T19, text)
    assert assist.completion(doc, len(text)) == []
    assert assist.hover(doc, text.index("pick") + 1) is None
    text = 'scene table_org\ntask t "x" pick('
    doc = ANALYZER.update("file:///y.lilo", T19, text)
    assert "tomato_sauce_1" in [i.label for i in assist.completion(doc, len(text))]
