"""The state the language server keeps per open document: its text, its check result, and the scene and
skill library it is checked against, found as ``lilo check FILE`` finds them."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from ..check import CheckResult, check_text
from ..scene import Scene
from ..skills import SkillLibrary
from ..worlds import Worlds
from ..yamlio import ConfigError, Located, read_yaml

_HEADER = re.compile(r"^[ \t]*(scene|skills)[ \t]+([A-Za-z_][A-Za-z0-9_]*)", re.MULTILINE)


@dataclass
class Document:
    """One open program and what checking it found.

    Attributes:
        uri: the client's URI of the document.
        path: its file, or None for an unsaved buffer (then headers are looked up from the cwd).
        text: the text as the client has it now.
        result: the check of ``text``.
        scene: the scene the program names (kept from the header lines while the text does not parse).
        library: the skill library, likewise.
        scene_file: where ``scene`` was loaded from.
        library_file: where ``library`` was loaded from.
        published: the other files (scene manifests, libraries) diagnostics were last published for.
    """

    uri: str
    path: Path | None
    text: str
    result: CheckResult
    scene: Scene | None = None
    library: SkillLibrary | None = None
    scene_file: Path | None = None
    library_file: Path | None = None
    published: set[str] = field(default_factory=set)

    @property
    def file(self) -> str:
        """The name diagnostics carry: the path, or the URI of an unsaved buffer."""
        return str(self.path) if self.path is not None else self.uri

    @property
    def base(self) -> Path:
        """The directory ``scene`` and ``skills`` headers are looked up from."""
        return self.path.parent if self.path is not None else Path.cwd()


class Analyzer:
    """Checks documents as they change; scenes, libraries and their YAML positions are cached by mtime."""

    def __init__(self) -> None:
        self.worlds = Worlds()
        self.documents: dict[str, Document] = {}
        self._located: dict[tuple[Path, float], Located | None] = {}

    def update(self, uri: str, path: Path | None, text: str) -> Document:
        """Check ``text`` as the new content of ``uri`` and remember it."""
        old = self.documents.get(uri)
        file = str(path) if path is not None else uri
        base = path.parent if path is not None else Path.cwd()
        result = check_text(text, file, worlds=self.worlds, base_dir=base)
        doc = Document(uri, path, text, result, published=old.published if old else set())
        names = self._header_names(result, text)
        doc.scene, doc.library = result.scene, result.library
        if result.program is None:  # the checker stopped at the syntax error: use the header lines
            doc.scene, _ = self.worlds.scene(None, names["scene"], base, file, None)
            doc.library, _ = self.worlds.library(None, names["skills"], base, file, None)
        if names["scene"] is not None:
            doc.scene_file = self.worlds.found("scene", None, names["scene"], base)
        doc.library_file = self.worlds.found("skills", None, names["skills"], base)
        self.documents[uri] = doc
        return doc

    def close(self, uri: str) -> Document | None:
        """Forget ``uri``; returns what was known of it."""
        return self.documents.pop(uri, None)

    def located(self, path: Path) -> Located | None:
        """The YAML document at ``path`` with the position of every key, or None when it cannot be read."""
        try:
            key = (path, path.stat().st_mtime)
        except OSError:
            return None
        if key not in self._located:
            try:
                self._located[key] = read_yaml(path)
            except ConfigError:
                self._located[key] = None
        return self._located[key]

    @staticmethod
    def _header_names(result: CheckResult, text: str) -> dict[str, str | None]:
        if result.program is not None:
            scene, skills = result.program.header("scene"), result.program.header("skills")
            return {
                "scene": scene.name.name if scene else None,
                "skills": skills.name.name if skills else None,
            }
        named: dict[str, str | None] = {"scene": None, "skills": None}
        for m in _HEADER.finditer(text):
            named.setdefault(m.group(1), None)
            if named[m.group(1)] is None:
                named[m.group(1)] = m.group(2)
        return named
