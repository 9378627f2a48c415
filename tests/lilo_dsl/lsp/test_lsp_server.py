"""``lilo lsp`` driven as an editor drives it: a subprocess on stdio, initialize, didOpen, didChange,
then completion, hover, definition, formatting, code actions and symbols, answers checked."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from lilo_dsl.lsp.client import StdioClient, uri_of

ROOT = Path(__file__).resolve().parents[3]
T19 = ROOT / "tasks" / "table_org.lilo"
SERVER = [sys.executable, "-c", "import sys; from lilo_dsl.cli import main; sys.exit(main(['lsp']))"]


class Editor:
    """One server and the documents opened in it."""

    def __init__(self, client: StdioClient) -> None:
        self.client = client
        self.versions: dict[str, int] = {}

    def open(self, path: Path, text: str | None = None) -> list[dict[str, Any]]:
        uri = uri_of(path)
        self.versions[uri] = 1
        body = path.read_text(encoding="utf-8") if text is None else text
        self.client.notify(
            "textDocument/didOpen",
            {"textDocument": {"uri": uri, "languageId": "lilo", "version": 1, "text": body}},
        )
        return self.diagnostics(uri)

    def change(self, path: Path, text: str) -> list[dict[str, Any]]:
        uri = uri_of(path)
        self.versions[uri] += 1
        self.client.notify(
            "textDocument/didChange",
            {"textDocument": {"uri": uri, "version": self.versions[uri]}, "contentChanges": [{"text": text}]},
        )
        return self.diagnostics(uri)

    def diagnostics(self, uri: str) -> list[dict[str, Any]]:
        params = self.client.wait_notification("textDocument/publishDiagnostics", lambda p: p["uri"] == uri)
        return list(params["diagnostics"])

    def at(self, method: str, path: Path, line: int, character: int, **extra: Any) -> Any:
        return self.client.request(
            method,
            {
                "textDocument": {"uri": uri_of(path)},
                "position": {"line": line, "character": character},
                **extra,
            },
        )

    def at_text(self, method: str, path: Path, text: str, marker: str, **extra: Any) -> Any:
        """``method`` at the position just past the first ``marker`` in ``text``."""
        offset = text.index(marker) + len(marker)
        line = text.count("\n", 0, offset)
        character = offset - (text.rfind("\n", 0, offset) + 1)
        return self.at(method, path, line, character, **extra)


@pytest.fixture(scope="module")
def editor() -> Iterator[Editor]:
    client = StdioClient(SERVER, cwd=ROOT)
    caps = client.initialize(ROOT)
    for provider in (
        "completionProvider",
        "hoverProvider",
        "definitionProvider",
        "documentFormattingProvider",
        "codeActionProvider",
        "documentSymbolProvider",
    ):
        assert provider in caps, provider
    yield Editor(client)
    assert client.close() == 0


def labels(answer: Any) -> list[str]:
    items = answer["items"] if isinstance(answer, dict) else answer
    return [i["label"] for i in items]


def lilo_check_json(path: Path) -> list[dict[str, Any]]:
    done = subprocess.run(
        [sys.executable, "-m", "lilo_dsl.cli", "check", "--json", str(path)],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    return list(json.loads(done.stdout)["diagnostics"])


def test_diagnostics_follow_the_text_with_the_codes_spans_and_messages_of_lilo_check(
    editor: Editor, tmp_path: Path
) -> None:
    program = tmp_path / "t19.lilo"
    text = T19.read_text(encoding="utf-8")
    program.write_text(text, encoding="utf-8")
    assert editor.open(program) == []
    broken = text.replace("place(tomato_sauce_1, basket_1)", "place(tomato_sauc_1, plate_1, relation=under)")
    broken = broken.replace("pick(black_bowl_2)", "pik(black_bowl_2)")
    got = editor.change(program, broken)
    program.write_text(broken, encoding="utf-8")
    want = lilo_check_json(program)
    assert len(want) >= 3
    assert [(d["code"], d["message"]) for d in got] == [(d["code"], d["message"]) for d in want]
    for g, w in zip(got, want, strict=True):
        assert g["range"]["start"] == {"line": w["line"] - 1, "character": w["column"] - 1}
        assert g["range"]["end"] == {"line": w["end_line"] - 1, "character": w["end_column"] - 1}
        assert g["severity"] == (1 if w["severity"] == "error" else 2)
    # Fixed again: the diagnostics are cleared.
    assert editor.change(program, text) == []


def test_a_syntax_error_is_reported_while_typing(editor: Editor, tmp_path: Path) -> None:
    program = tmp_path / "typing.lilo"
    editor.open(program, "scene table_org\npick(tomato_sauce_1) -> place(")
    got = editor.change(program, "scene table_org\npick(tomato_sauce_1) -> place(tomato_sauce_1,")
    assert [d["code"] for d in got] == ["L001"]
    assert got[0]["range"]["start"]["line"] == 1


def test_positions_count_utf16_code_units(editor: Editor, tmp_path: Path) -> None:
    program = tmp_path / "emoji.lilo"
    got = editor.open(
        program, 'task t "🤖🤖" scene table_org\npick(tomato_sauce_1) -> place(tomato_sauce_1, baskt_1)'
    )
    assert [d["code"] for d in got] == ["L201"]
    got = editor.change(program, 'task t "🤖🤖" scene tabl_org\npick(x) -> place(x, y)')
    assert [d["code"] for d in got] == ["E001"]
    # `tabl_org` is the 19th character; the two emoji are two UTF-16 code units each.
    assert got[0]["range"]["start"] == {"line": 0, "character": 20}


def test_the_scene_beside_the_program_is_used_and_definition_goes_to_its_line(
    editor: Editor, tmp_path: Path
) -> None:
    (tmp_path / "scenes").mkdir()
    scene = tmp_path / "scenes" / "den.yaml"
    scene.write_text(
        "scene: den\nobjects:\n  teapot_1: {category: teapot, kinds: [graspable], label: blue teapot}\n"
        "  shelf_1: {category: shelf, kinds: [surface]}\n",
        encoding="utf-8",
    )
    program = tmp_path / "den.lilo"
    text = "scene den\npick(teapot_1) -> place(teapot_1, shelf_1)\n"
    assert editor.open(program, text) == []
    loc = editor.at_text("textDocument/definition", program, text, "place(tea")
    assert loc["uri"] == uri_of(scene)
    assert loc["range"]["start"] == {"line": 2, "character": 2}
    assert loc["range"]["end"] == {"line": 2, "character": 10}
    hover = editor.at_text("textDocument/hover", program, text, "place(teapot_1, sh")
    assert "shelf_1" in hover["contents"]["value"] and "`surface`" in hover["contents"]["value"]
    hover = editor.at_text("textDocument/hover", program, text, "pick(te")
    assert "category `teapot`" in hover["contents"]["value"] and "blue teapot" in hover["contents"]["value"]


def test_completion_offers_what_fits_where_the_cursor_is(editor: Editor, tmp_path: Path) -> None:
    program = tmp_path / "complete.lilo"
    text = (
        "scene table_org\ngoal in(tomato_sauce_1, basket_1)\n\npick(tomato_sauce_1)\n"
        "  -> place(tomato_sauce_1, basket_1, relation=in) [on_fail=retry, retries=2]\n"
    )
    editor.open(program, text)
    after_pick = labels(editor.at_text("textDocument/completion", program, text, "pick("))
    assert "tomato_sauce_2" in after_pick and "black_bowl_1" in after_pick
    assert "basket_1" not in after_pick and "plate_1" not in after_pick
    target = labels(editor.at_text("textDocument/completion", program, text, "place(tomato_sauce_1, "))
    assert {"basket_1", "plate_1", "bottom_drawer", "black_bowl_1"} <= set(target)
    assert "tomato_sauce_2" not in target
    relation = labels(editor.at_text("textDocument/completion", program, text, "relation="))
    assert relation == ["in", "on", "right_of", "left_of"]
    keywords = labels(editor.at_text("textDocument/completion", program, text, "basket_1, "))
    assert keywords == ["relation="]
    options = labels(editor.at_text("textDocument/completion", program, text, "["))
    assert options == ["retries=", "on_fail=", "timeout="]
    on_fail = labels(editor.at_text("textDocument/completion", program, text, "on_fail="))
    assert on_fail == ["recover", "retry", "backtrack", "skip", "fail"]
    predicates = labels(editor.at_text("textDocument/completion", program, text, "goal "))
    assert {"in", "on", "open", "closed", "lifted", "holding", "not"} <= set(predicates)
    assert "pick" not in predicates
    in_atom = labels(editor.at_text("textDocument/completion", program, text, "goal in("))
    assert "basket_1" in in_atom and "tomato_sauce_1" in in_atom
    skills = labels(editor.at_text("textDocument/completion", program, text, "  -> "))
    assert {"pick", "place", "open", "close", "turn_on", "turn_off"} <= set(skills)
    assert "tomato_sauce_1" not in skills
    scenes = labels(editor.at_text("textDocument/completion", program, text, "scene "))
    assert "table_org" in scenes and "kitchen_org" in scenes


def test_completion_works_in_text_that_does_not_parse(editor: Editor, tmp_path: Path) -> None:
    program = tmp_path / "half.lilo"
    text = "scene table_org\npick(tomato_sauce_1) -> place(tomato_sauce_1, "
    assert [d["code"] for d in editor.open(program, text)] == ["L001"]
    got = labels(editor.at("textDocument/completion", program, 1, len(text.split("\n")[1])))
    assert "basket_1" in got and "tomato_sauce_2" not in got


def test_hover_gives_a_skills_signature(editor: Editor) -> None:
    text = T19.read_text(encoding="utf-8")
    editor.open(T19)
    value = editor.at_text("textDocument/hover", T19, text, "-> pla")["contents"]["value"]
    assert (
        "place(obj: graspable, target: container | surface, relation=in | on | right_of | left_of)" in value
    )
    assert "holding(obj) → empty" in value
    value = editor.at_text("textDocument/hover", T19, text, "goal i")["contents"]["value"]
    assert "in(x1, x2)" in value
    value = editor.at_text("textDocument/hover", T19, text, "bottom_dr")["contents"]["value"]
    assert "category `drawer`" in value and "`container`, `articulated`" in value and "bottom drawer" in value


def test_definition_of_an_object_is_its_line_in_the_scene_yaml(editor: Editor) -> None:
    text = T19.read_text(encoding="utf-8")
    editor.open(T19)
    loc = editor.at_text("textDocument/definition", T19, text, "place(cream_cheese_2, bask")
    scene = ROOT / "tasks" / "scenes" / "table_org.yaml"
    assert loc["uri"] == uri_of(scene)
    line = scene.read_text(encoding="utf-8").split("\n")[loc["range"]["start"]["line"]]
    assert line.strip().startswith("basket_1:")
    loc = editor.at_text("textDocument/definition", T19, text, "-> pic")
    assert loc["uri"].endswith("/skills/libero.yaml")


def test_formatting_is_lilo_fmt(editor: Editor, tmp_path: Path) -> None:
    program = tmp_path / "messy.lilo"
    text = "scene   table_org\npick( tomato_sauce_1 )->place(tomato_sauce_1,basket_1)  [retries=2]\n"
    program.write_text(text, encoding="utf-8")
    editor.open(program)
    edits = editor.client.request(
        "textDocument/formatting",
        {"textDocument": {"uri": uri_of(program)}, "options": {"tabSize": 2, "insertSpaces": True}},
    )
    want = subprocess.run(
        [sys.executable, "-m", "lilo_dsl.cli", "fmt", str(program)],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert len(edits) == 1 and edits[0]["newText"] == want
    assert edits[0]["range"]["start"] == {"line": 0, "character": 0}
    assert edits[0]["range"]["end"] == {"line": 2, "character": 0}
    editor.change(program, want)
    assert (
        editor.client.request(
            "textDocument/formatting",
            {"textDocument": {"uri": uri_of(program)}, "options": {"tabSize": 2, "insertSpaces": True}},
        )
        == []
    )


def test_code_actions_are_the_checkers_fixes_and_fix_all_is_lilo_check_fix(
    editor: Editor, tmp_path: Path
) -> None:
    program = tmp_path / "typo.lilo"
    text = (
        "scene table_org\npick(tomato_sauce_1) -> place(tomato_sauce_1, baskt_1) -> pik(black_bowl_2)\n"
        "  -> place(black_bowl_2, plate_1)\n"
    )
    program.write_text(text, encoding="utf-8")
    diags = editor.open(program)
    assert {d["code"] for d in diags} == {"L201", "L101"}
    l201 = next(d for d in diags if d["code"] == "L201")
    actions = editor.client.request(
        "textDocument/codeAction",
        {
            "textDocument": {"uri": uri_of(program)},
            "range": l201["range"],
            "context": {"diagnostics": [l201]},
        },
    )
    quick = [a for a in actions if a["kind"] == "quickfix"]
    assert quick and quick[0]["isPreferred"] is True and "basket_1" in quick[0]["title"]
    (edit,) = quick[0]["edit"]["changes"][uri_of(program)]
    assert edit == {"range": l201["range"], "newText": "basket_1"}
    fix_all = [a for a in actions if a["kind"] == "source.fixAll.lilo"]
    assert len(fix_all) == 1
    new_text = fix_all[0]["edit"]["changes"][uri_of(program)][0]["newText"]
    subprocess.run(
        [sys.executable, "-m", "lilo_dsl.cli", "check", "--fix", str(program)], capture_output=True
    )
    assert new_text == program.read_text(encoding="utf-8")
    assert "place(tomato_sauce_1, basket_1)" in new_text and "pick(black_bowl_2)" in new_text


def test_document_symbols_are_the_steps_in_their_groups(editor: Editor, tmp_path: Path) -> None:
    program = tmp_path / "groups.lilo"
    text = (
        "scene table_org\npick(tomato_sauce_1)\n"
        "  -> { place(tomato_sauce_1, basket_1) -> pick(black_bowl_1) } [retries=2]\n"
        "  -> place(black_bowl_1, plate_1) | place(black_bowl_1, bottom_drawer)\n"
    )
    assert editor.open(program, text) == []
    syms = editor.client.request("textDocument/documentSymbol", {"textDocument": {"uri": uri_of(program)}})
    assert [s["name"] for s in syms] == [
        "1 pick(tomato_sauce_1)",
        "group {2–3} [retries=2]",
        "alternatives (2)",
    ]
    assert [c["name"] for c in syms[1]["children"]] == [
        "2 place(tomato_sauce_1, basket_1)",
        "3 pick(black_bowl_1)",
    ]
    assert [c["name"] for c in syms[2]["children"]] == [
        "4 place(black_bowl_1, plate_1)",
        "5 place(black_bowl_1, bottom_drawer)",
    ]
    assert syms[0]["selectionRange"] == {
        "start": {"line": 1, "character": 0},
        "end": {"line": 1, "character": 4},
    }


def test_without_pygls_lilo_lsp_says_how_to_install_it() -> None:
    code = "import sys; sys.modules['pygls'] = None\nfrom lilo_dsl.cli import main\nsys.exit(main(['lsp']))"
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert done.returncode == 2
    assert "pip install 'lilo[lsp]'" in done.stderr


def test_the_server_imports_neither_the_runtime_nor_torch_nor_pybullet() -> None:
    code = (
        "import sys, lilo_dsl.lsp.server\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('runtime', 'torch', 'pybullet', 'cv2')))"
    )
    done = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"


def test_a_broken_scene_manifests_diagnostics_are_published_for_the_manifest(
    editor: Editor, tmp_path: Path
) -> None:
    (tmp_path / "scenes").mkdir()
    scene = tmp_path / "scenes" / "bad.yaml"
    scene.write_text("scene: bad\nobjects:\n  cup_1: {category: cup, kinds: [edible]}\n", encoding="utf-8")
    program = tmp_path / "bad.lilo"
    editor.open(program, "scene bad\npick(cup_1) -> place(cup_1, cup_1)\n")
    params = editor.client.wait_notification(
        "textDocument/publishDiagnostics", lambda p: p["uri"] == uri_of(scene)
    )
    (diag,) = params["diagnostics"]
    assert diag["code"] == "E002" and "kinds" in diag["message"]
    assert diag["range"]["start"]["line"] == 2
    scene.write_text("scene: bad\nobjects:\n  cup_1: {category: cup, kinds: [graspable]}\n", encoding="utf-8")
    later = scene.stat().st_mtime + 10  # the server reloads a manifest whose mtime changed
    os.utime(scene, (later, later))
    editor.change(program, "scene bad\npick(cup_1) -> place(cup_1, cup_1)\n")
    cleared = editor.client.wait_notification(
        "textDocument/publishDiagnostics", lambda p: p["uri"] == uri_of(scene)
    )
    assert cleared["diagnostics"] == []
