"""The learned policy's instruction encoding: a word vocabulary built from the training instructions.

Nothing is downloaded: the vocabulary is the lowercase words of the dataset's instructions (the skill
library's templates with object names filled in) and one token per skill name, saved in the checkpoint.
A word never seen in training maps to ``<unk>``; an instruction longer than ``max_tokens`` is cut.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import numpy.typing as npt

PAD, UNK = "<pad>", "<unk>"
MAX_TOKENS = 16
"""Tokens per instruction (the skill token first, then the words); the library's longest instruction
("put the ... in the ...") has about ten words."""
_WORD = re.compile(r"[a-z0-9]+")


def words(instruction: str) -> list[str]:
    """The lowercase alphanumeric words of an instruction (``black_bowl`` → ``black``, ``bowl``)."""
    return _WORD.findall(instruction.lower().replace("_", " "))


def skill_token(skill: str) -> str:
    """The token that names a skill (``<skill:pick>``); an empty name gives ``<skill:>``."""
    return f"<skill:{skill}>"


@dataclass(frozen=True)
class Vocabulary:
    """Token ↔ id; id 0 is padding, id 1 the unknown word.

    Attributes:
        tokens: every token, in id order (``tokens[0] == PAD``, ``tokens[1] == UNK``).
        max_tokens: the encoded length of an instruction.
    """

    tokens: tuple[str, ...]
    max_tokens: int = MAX_TOKENS

    @staticmethod
    def build(instructions: Iterable[str], skills: Iterable[str], max_tokens: int = MAX_TOKENS) -> Vocabulary:
        """The vocabulary of the given instructions' words and skill names, in sorted order."""
        found = {w for text in instructions for w in words(text)} | {skill_token(s) for s in skills}
        return Vocabulary((PAD, UNK, *sorted(found)), max_tokens)

    def __len__(self) -> int:
        return len(self.tokens)

    @cached_property
    def _index(self) -> dict[str, int]:
        return {t: i for i, t in enumerate(self.tokens)}

    def encode(self, instruction: str, skill: str) -> npt.NDArray[np.int64]:
        """(max_tokens,) int64 ids: the skill token, the instruction's words, then padding."""
        seq = [skill_token(skill), *words(instruction)][: self.max_tokens]
        ids = np.zeros(self.max_tokens, dtype=np.int64)
        ids[: len(seq)] = [self._index.get(t, 1) for t in seq]
        return ids

    def unknown(self, instruction: str, skill: str) -> list[str]:
        """The tokens of an instruction that the vocabulary does not know (they encode as ``<unk>``)."""
        return [t for t in [skill_token(skill), *words(instruction)] if t not in self._index]
