"""Completion and hover: what may be written at a position, and what a name under the cursor is."""

from __future__ import annotations

from dataclasses import dataclass

from lsprotocol import types

from ..check import BUDGET_ENTRIES, GROUP_OPTIONS, STEP_OPTIONS
from ..resources import resource_dir
from ..scene import Scene
from ..skills import Keyword, SkillDef, SkillLibrary
from .analysis import Document
from .context import HEADERS, Context, context_at, word_bounds

_KIND = types.CompletionItemKind


def signature(name: str, skill: SkillDef) -> str:
    """``place(obj: graspable, target: container | surface, relation=in | on | right_of | left_of)``."""
    parts = [f"{p.name}: {' | '.join(p.kinds)}" for p in skill.params]
    parts += [f"{k}={_type_words(d)}" for k, d in skill.keywords.items()]
    return f"{name}({', '.join(parts)})"


def _type_words(decl: Keyword) -> str:
    return " | ".join(decl.choices) if decl.choices else decl.type


def _keyword_doc(name: str, decl: Keyword) -> str:
    default = f" (default `{decl.default}`)" if decl.default is not None else ""
    doc = f": {decl.doc}" if decl.doc else ""
    return f"`{name}={_type_words(decl)}`{default}{doc}"


def skill_markdown(name: str, skill: SkillDef, library: str) -> str:
    """The hover text of a skill: signature, what it does, its hand rule, its keywords."""
    lines = [f"```lilo\n{signature(name, skill)}\n```", skill.doc, ""]
    lines.append(f"hand: {skill.hand.before} → {skill.hand.after}")
    lines += [f"- {p.name}: {p.doc}" for p in skill.params if p.doc]
    lines += [f"- {_keyword_doc(k, d)}" for k, d in skill.keywords.items()]
    if skill.retries is not None:
        lines.append(f"retries: {skill.retries}")
    lines.append(f"\nlibrary `{library}`")
    return "\n".join(lines)


def object_markdown(name: str, scene: Scene) -> str | None:
    """The hover text of an object reference (an instance, or a category naming one): category, kinds,
    label; None when ``name`` is not in the scene."""
    instances = [name] if name in scene.objects else scene.by_category().get(name, [])
    if not instances:
        return None
    out = []
    for inst in instances:
        obj = scene.objects[inst]
        out.append(
            f"**{inst}**: category `{obj.category}`,"
            f" kinds {', '.join(f'`{k}`' for k in obj.kinds) or 'none'}, label “{obj.words}”"
        )
    if len(instances) > 1:
        out.insert(0, f"`{name}` is ambiguous: {len(instances)} objects of that category")
    out.append(f"\nscene `{scene.scene}`")
    return "\n\n".join(out)


@dataclass(frozen=True)
class Role:
    """What a word of the program is: a ``skill``, ``predicate``, ``object``, ``keyword`` (a keyword
    parameter, option or budget entry), ``value`` of a keyword, or the name of a ``header``."""

    role: str
    word: str
    start: int
    end: int
    context: Context


def role_at(text: str, offset: int) -> Role | None:
    """The role of the word at ``offset``, or None where there is no name."""
    start, end = word_bounds(text, offset)
    word = text[start:end]
    if not word or word[0].isdigit():
        return None
    ctx = context_at(text, start)
    if ctx.in_text:
        return None
    after = text[end:].lstrip(" \t")
    frame = ctx.frame
    if ctx.header_arg:
        role = ctx.prev or "header"
    elif word in HEADERS and frame is None:
        role = "header"
    elif after.startswith("=") and frame is not None and frame.kind in ("call", "options", "budget"):
        role = "keyword"
    elif frame is not None and frame.kind in ("call", "options", "budget") and frame.keyword is not None:
        role = "value"
    elif after.startswith("("):
        # A name after a complete goal atom at the top level starts the chain.
        in_goal = ctx.section == "goal" and not (frame is None and ctx.prev == ")")
        role = "predicate" if in_goal else "skill"
    elif frame is not None and frame.kind in ("call", "atom"):
        role = "object"
    else:
        return None
    return Role(role, word, start, end, ctx)


def hover(doc: Document, offset: int) -> str | None:
    """Markdown for the word at ``offset``: a skill's signature, an object's category, kinds and label,
    a predicate, or a keyword's type."""
    r = role_at(doc.text, offset)
    lib, scene = doc.library, doc.scene
    if r is None:
        return None
    if r.role == "skill" and lib is not None and r.word in lib.skills:
        return skill_markdown(r.word, lib.skills[r.word], lib.library)
    if r.role == "predicate" and lib is not None and r.word in lib.predicates:
        pred = lib.predicates[r.word]
        return f"```lilo\n{r.word}({', '.join(f'x{i + 1}' for i in range(pred.arity))})\n```\n{pred.doc}"
    if r.role == "object" and scene is not None:
        return object_markdown(r.word, scene)
    if r.role == "keyword":
        decl = _keywords(r.context, lib).get(r.word)
        return _keyword_doc(r.word, decl) if decl is not None else None
    if r.role == "scene" and scene is not None:
        return f"scene `{scene.scene}`: {len(scene.objects)} objects" + (
            f"\n\n{scene.description}" if scene.description else ""
        )
    if r.role == "skills" and lib is not None:
        return f"skill library `{lib.library}`: {', '.join(f'`{s}`' for s in lib.skills)}"
    return None


def _keywords(ctx: Context, lib: SkillLibrary | None) -> dict[str, Keyword]:
    """The keyword declarations that apply in the innermost bracket of ``ctx``."""
    frame = ctx.frame
    if frame is None:
        return {}
    if frame.kind == "options":
        return GROUP_OPTIONS if frame.name == "group" else STEP_OPTIONS
    if frame.kind == "budget":
        return BUDGET_ENTRIES
    if frame.kind == "call" and lib is not None and frame.name in lib.skills:
        return lib.skills[frame.name].keywords
    return {}


def completion(doc: Document, offset: int) -> list[types.CompletionItem]:
    """What may be written at ``offset``: skills, the objects a parameter accepts, keyword parameters,
    options and their values, predicates, header words and names of scenes and libraries."""
    ctx = context_at(doc.text, offset)
    lib, scene = doc.library, doc.scene
    frame = ctx.frame
    if ctx.in_text:
        return []
    if ctx.header_arg:
        return _names(ctx.prev or "", doc)
    if frame is not None and frame.kind in ("call", "options", "budget"):
        decls = _keywords(ctx, lib)
        if frame.keyword is not None:
            decl = decls.get(frame.keyword)
            return _values(decl) if decl is not None else []
        items = [
            types.CompletionItem(
                label=f"{k}=",
                kind=_KIND.Property,
                detail=_type_words(d),
                documentation=d.doc,
                filter_text=k,
            )
            for k, d in decls.items()
        ]
        if frame.kind == "call" and lib is not None and frame.name in lib.skills:
            params = lib.skills[frame.name].params
            if frame.objects < len(params):
                return _objects(scene, params[frame.objects].kinds, frame.name, params[frame.objects].name)
        return items
    if frame is not None and frame.kind == "atom":
        return _objects(scene, (), frame.name, None)
    if ctx.section == "goal":
        if ctx.prev in ("goal", "and", "or", "not", "("):
            return [*_predicates(lib), types.CompletionItem(label="not", kind=_KIND.Keyword)]
        if ctx.prev == ")":
            return [types.CompletionItem(label=w, kind=_KIND.Keyword) for w in ("and", "or")] + _skills(lib)
        return []
    if ctx.prev in (None, "->", "|", "{") or (ctx.section != "chain" and ctx.prev not in HEADERS):
        headers = [types.CompletionItem(label=h, kind=_KIND.Keyword) for h in HEADERS]
        return _skills(lib) + (headers if ctx.section != "chain" else [])
    return []


def _skills(lib: SkillLibrary | None) -> list[types.CompletionItem]:
    if lib is None:
        return []
    return [
        types.CompletionItem(
            label=name,
            kind=_KIND.Function,
            detail=signature(name, skill),
            documentation=types.MarkupContent(
                kind=types.MarkupKind.Markdown, value=skill_markdown(name, skill, lib.library)
            ),
        )
        for name, skill in lib.skills.items()
    ]


def _objects(
    scene: Scene | None, kinds: tuple[str, ...], skill: str, param: str | None
) -> list[types.CompletionItem]:
    """The scene's instances having one of ``kinds`` (every instance when ``kinds`` is empty)."""
    if scene is None:
        return []
    fits = f"fits `{param}` of `{skill}`" if param else None
    return [
        types.CompletionItem(
            label=name,
            kind=_KIND.Variable,
            detail=f"{obj.category}: {', '.join(obj.kinds)}",
            documentation=fits,
        )
        for name, obj in scene.objects.items()
        if not kinds or any(k in obj.kinds for k in kinds)
    ]


def _values(decl: Keyword) -> list[types.CompletionItem]:
    choices: tuple[str, ...] = decl.choices
    if decl.type == "bool":
        choices = ("true", "false")
    return [
        types.CompletionItem(label=c, kind=_KIND.EnumMember, detail=decl.doc, preselect=c == decl.default)
        for c in choices
    ]


def _predicates(lib: SkillLibrary | None) -> list[types.CompletionItem]:
    if lib is None:
        return []
    return [
        types.CompletionItem(label=n, kind=_KIND.Function, detail=f"arity {p.arity}", documentation=p.doc)
        for n, p in lib.predicates.items()
    ]


def _names(header: str, doc: Document) -> list[types.CompletionItem]:
    """Scene names for ``scene``, library names for ``skills`` (beside the program, then shipped)."""
    if header == "scene":
        dirs, kind = [doc.base / "scenes", resource_dir("tasks") / "scenes"], "scene"
    elif header == "skills":
        dirs, kind = [doc.base / "skills", resource_dir("skills")], "skill library"
    else:
        return []
    names = sorted({p.stem for d in dirs if d.is_dir() for p in d.glob("*.yaml")})
    return [types.CompletionItem(label=n, kind=_KIND.Module, detail=kind) for n in names]
