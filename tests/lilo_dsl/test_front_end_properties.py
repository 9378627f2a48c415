"""Properties of the front end over generated and mutated programs (hypothesis).

- the formatter round-trips: ``parse(fmt(p)) == parse(p)``, ``fmt`` is idempotent and keeps comments;
- lark's own parser (its lexer and LALR loop) builds the same AST, spans included, as ours;
- every node the parser builds without validation (``ast.assemble``) is what validation builds;
- no text at all makes ``check`` raise: everything comes back as diagnostics inside the text.
"""

from __future__ import annotations

import re
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lilo_dsl import ast
from lilo_dsl.check import check_text
from lilo_dsl.diagnostics import CODES
from lilo_dsl.fmt import format_program
from lilo_dsl.parser import RESERVED, grammar, parse
from lilo_dsl.worlds import Worlds

ROOT = Path(__file__).resolve().parents[2]
CORPUS = sorted((ROOT / "tasks").rglob("*.lilo"))
WORLDS = Worlds()
SETTINGS = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])

names = st.one_of(
    st.sampled_from(["pick", "place", "stack", "basket_1", "plate", "black_bowl_2", "relation", "x", "_"]),
    st.builds(str.__add__, st.sampled_from("abgnoPZ_"), st.text("adnort_09", max_size=5)).filter(
        lambda n: n not in RESERVED
    ),
)
numbers = st.builds(
    lambda sign, digits, frac, exp, unit: f"{sign}{digits}{frac}{exp}{unit}",
    st.sampled_from(["", "-"]),
    st.integers(0, 999).map(str),
    st.sampled_from(["", ".5", ".25", ".0"]),
    st.sampled_from(["", "e3", "E-2"]),
    st.sampled_from(["", "cm", "mm", "m", "deg", "rad", "s", "ms", "furlong"]),
)
strings = st.text(alphabet='ab "\\\nτ', max_size=6).map(
    lambda s: '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
)
scalars = st.one_of(numbers, strings, names, st.sampled_from(["true", "false"]))
values = st.recursive(
    scalars,
    lambda inner: st.lists(inner, min_size=1, max_size=3).map(lambda v: ["(", _commas(v), ")"]),
    max_leaves=4,
)


def _kwargs(draw: st.DrawFn, at_least: int = 0) -> list[object]:
    return [[draw(names), "=", draw(values)] for _ in range(draw(st.integers(at_least, at_least + 1)))]


@st.composite
def calls(draw: st.DrawFn) -> list[object]:
    args = [draw(names) for _ in range(draw(st.integers(0, 2)))] + _kwargs(draw)
    out: list[object] = [draw(names), "(", _commas(args), ")"]
    if draw(st.booleans()):
        out += ["[", _commas(_kwargs(draw, 1)), "]"]
    return out


def _commas(items: list[object]) -> list[object]:
    out: list[object] = []
    for i, item in enumerate(items):
        out += [",", item] if i else [item]
    return out


def chains(depth: int = 2) -> st.SearchStrategy[list[object]]:
    units = CALLS if depth == 0 else st.one_of(CALLS, CALLS, groups(depth - 1))
    alts = st.lists(units, min_size=1, max_size=2).map(lambda u: _join(u, "|"))
    return st.lists(alts, min_size=1, max_size=3).map(lambda a: _join(a, "->"))


def groups(depth: int) -> st.SearchStrategy[list[object]]:
    return st.builds(
        lambda body, opts: ["{", body, "}", *opts],
        chains(depth),
        st.sampled_from([[], ["[", "retries", "=", "2", "]"]]),
    )


CALLS = calls()


def _join(items: list[object], sep: str) -> list[object]:
    out: list[object] = []
    for i, item in enumerate(items):
        out += [sep, item] if i else [item]
    return out


atoms = st.builds(lambda p, a: [p, "(", _commas(list(a)), ")"], names, st.lists(names, max_size=3))
conds = st.recursive(
    atoms,
    lambda inner: st.one_of(
        st.lists(inner, min_size=2, max_size=3).map(lambda c: _join(c, "and")),
        st.lists(inner, min_size=2, max_size=3).map(lambda c: _join(c, "or")),
        inner.map(lambda c: ["not", c]),
        inner.map(lambda c: ["(", c, ")"]),
    ),
    max_leaves=6,
)


@st.composite
def headers(draw: st.DrawFn) -> list[object]:
    options = {
        "task": ["task", draw(names), *draw(st.sampled_from([[], [draw(strings)]]))],
        "scene": ["scene", draw(names)],
        "skills": ["skills", draw(names)],
        "goal": ["goal", draw(conds)],
        "budget": ["budget", "(", _commas(_kwargs(draw, 1)), ")"],
    }
    kinds = draw(st.lists(st.sampled_from(sorted(options)), max_size=5))
    return [options[k] for k in kinds]


HEADERS = headers()
CHAINS = chains()


def _tokens(tree: object) -> list[str]:
    if isinstance(tree, str):
        return [tree]
    assert isinstance(tree, list)
    return [t for item in tree for t in _tokens(item)]


SEPARATORS = st.sampled_from(
    [" ", " ", " ", "", "\n", "\n\n  ", "\t", "  # note\n", "\n# line -> (\n", " #\n"]
)


@st.composite
def programs(draw: st.DrawFn) -> str:
    """Program text from the grammar, tokens joined by random whitespace and comments."""
    tree = [draw(HEADERS), draw(st.one_of(st.just([]), CHAINS))]
    tokens = _tokens(tree)
    out = [draw(st.sampled_from(["", "# leading\n", "\n"]))]
    for i, tok in enumerate(tokens):
        if i:
            sep = draw(SEPARATORS)
            # Two names, numbers or keywords need space between them to stay two tokens.
            if sep in ("", "\t") or sep.strip() == "":
                word = re.compile(r"[\w.\"]")
                if not sep and (word.match(tok[:1]) and word.match(out[-1][-1:])):
                    sep = " "
            out.append(sep)
        out.append(tok)
    out.append(draw(st.sampled_from(["", "\n", "  # trailing", "\n# tail\n"])))
    return "".join(out)


def _comment_texts(text: str) -> list[str]:
    return sorted(c.text for c in parse(text).comments)


@SETTINGS
@given(programs())
def test_formatter_round_trips(text: str) -> None:
    parsed = parse(text)
    assert parsed.program is not None, [d.message for d in parsed.diagnostics]
    formatted = format_program(parsed.program, parsed.comments)
    again = parse(formatted)
    assert again.program == parsed.program
    assert format_program(again.program, again.comments) == formatted
    assert _comment_texts(formatted) == _comment_texts(text)


@SETTINGS
@given(programs())
def test_lark_builds_the_same_ast(text: str) -> None:
    ours = parse(text).program
    assert ours is not None
    theirs = grammar().lark.parse(text)
    assert isinstance(theirs, ast.Program)
    assert theirs.model_dump() == ours.model_dump()


def _nodes(value: object) -> list[ast.Node]:
    """Every node under ``value`` (a node, or a tuple of them), itself included."""
    found: list[ast.Node] = []
    stack = [value]
    while stack:
        item = stack.pop()
        if isinstance(item, tuple):
            stack.extend(item)
        elif isinstance(item, ast.Node):
            found.append(item)
            stack.extend(getattr(item, name) for name in type(item).model_fields)
    return found


def _assert_valid_nodes(program: ast.Program) -> None:
    for node in _nodes(program):
        model = type(node)
        assert list(node.__dict__) == list(model.model_fields), model.__name__
        again = model.model_validate(node.model_dump())
        assert again.model_dump() == node.model_dump()


@SETTINGS
@given(programs())
def test_assembled_nodes_are_what_validation_builds(text: str) -> None:
    program = parse(text).program
    assert program is not None
    _assert_valid_nodes(program)


def test_assembled_nodes_of_the_corpus_validate() -> None:
    for path in CORPUS:
        program = parse(path.read_text(encoding="utf-8"), str(path)).program
        assert program is not None, path
        _assert_valid_nodes(program)


def _assert_only_diagnostics(text: str) -> None:
    result = check_text(text, "fuzz.lilo", worlds=WORLDS, base_dir=ROOT / "tasks")
    lines = text.count("\n") + 1
    for d in result.diagnostics:
        assert d.code in CODES
        if d.file == "fuzz.lilo":
            assert 1 <= d.line <= d.end_line <= lines and d.column >= 1, d
    if result.ok:
        assert result.plan is not None or result.program is None
    if result.program is not None:
        formatted = format_program(result.program, result.comments)
        assert parse(formatted).program == result.program


@SETTINGS
@given(
    st.text(
        alphabet=st.sampled_from(list('pick(a, b)->|{}[]=#"\\\n goal not and or 1.5cm-_τ\x00')), max_size=80
    )
)
def test_random_text_gives_only_diagnostics(text: str) -> None:
    _assert_only_diagnostics(text)


TOKEN = re.compile(r"\s+|#[^\n]*|\"(?:[^\"\\\n]|\\.)*\"|[A-Za-z0-9_.]+|->|.", re.S)


@st.composite
def mutants(draw: st.DrawFn) -> str:
    """A corpus program with a few tokens deleted, duplicated or swapped."""
    tokens = TOKEN.findall(draw(st.sampled_from(CORPUS)).read_text(encoding="utf-8"))
    for _ in range(draw(st.integers(1, 3))):
        i = draw(st.integers(0, len(tokens) - 1))
        op = draw(st.sampled_from(["delete", "duplicate", "swap"]))
        if op == "delete":
            del tokens[i]
        elif op == "duplicate":
            tokens.insert(i, tokens[i])
        else:
            j = draw(st.integers(0, len(tokens) - 1))
            tokens[i], tokens[j] = tokens[j], tokens[i]
    return "".join(tokens)


@SETTINGS
@given(mutants())
def test_mutated_programs_give_only_diagnostics(text: str) -> None:
    _assert_only_diagnostics(text)


@SETTINGS
@given(programs(), st.floats(0.0, 1.0))
def test_the_expected_set_is_exactly_what_lark_accepts(text: str, cut: float) -> None:
    """What an L001 says was expected after a prefix: every terminal in it gets past lark's parser
    there, and every other terminal is rejected (LALR's merged lookaheads are not offered)."""
    from lark.exceptions import UnexpectedInput
    from lark.lexer import Token

    from lilo_dsl.lalr import lark_tokens
    from lilo_dsl.parser import lex
    from lilo_dsl.syntax_errors import accepted_after

    tokens = lex(text, [])
    prefix = tokens[: int(cut * len(tokens))]
    accepted = accepted_after(prefix)
    assert accepted is not None  # a prefix of a valid program
    g = grammar()
    state = g.lark.parse_interactive(None).parser_state
    for tok in lark_tokens(prefix):
        state.feed_token(tok)
    terminals = {t.name for t in g.lark.terminals if t.name not in ("WS", "COMMENT")} | {"$END"}
    for kind in terminals:
        value = g.literal.get(kind, {"NAME": "x", "NUMBER": "1", "STRING": '""'}.get(kind, ""))
        try:
            state.copy(deepcopy_values=False).feed_token(Token(kind, value, 0, end_pos=0), kind == "$END")
            passed = True
        except UnexpectedInput:
            passed = False
        assert passed == (kind in accepted), kind


def test_the_plans_assembled_control_nodes_validate() -> None:
    from pydantic import BaseModel

    for path in CORPUS:
        result = check_text(path.read_text(encoding="utf-8"), str(path), worlds=WORLDS, base_dir=path.parent)
        assert result.plan is not None, path
        stack: list[object] = [result.plan.root]
        while stack:
            node = stack.pop()
            if isinstance(node, tuple):
                stack.extend(node)
            elif isinstance(node, BaseModel):
                model = type(node)
                assert list(node.__dict__) == list(model.model_fields), model.__name__
                assert model.model_validate(node.model_dump()).model_dump() == node.model_dump()
                stack.extend(getattr(node, name) for name in model.model_fields)
