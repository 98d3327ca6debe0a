"""Synthetic spoken commands with ASR-like noise, and the intent/slot metrics.

Paper 03 (Ribeiro et al., CHARMIE), Sec. 2.2.4: the robot hears keyword commands that start
with "CHARMIE" through CMU Sphinx. The paper publishes no utterances, so issue 14 item 8
asks for ≥ 500 synthetic ones; this generator is ours:

* templates per intent (:data:`TEMPLATES`) with slots ``{room}``, ``{object}``, ... filled
  from a :class:`~airis.service_robot.speech.Vocabulary`, or fixed (``{object=bag}``, a
  slot only if the vocabulary has it); the gold slots are exactly the filled ones; every
  command starts with a wake phrase;
* a share (:attr:`NoiseRates.unaddressed`) of commands is not addressed to the robot (no
  wake word, or another person's name): gold intent ``"none"``, no slots;
* ASR-like noise at named rates (:class:`NoiseRates`): the wake word replaced by a sound-alike
  (:data:`WAKE_VARIANTS`), slot words misspelt by phonetic rules (:func:`misspell`), homophones
  (:data:`HOMOPHONES`), words dropped, fillers inserted, case and punctuation lost. Drops
  spare the wake word, slot words and cue words (:data:`PROTECTED`): the keywords a speaker
  stresses, and without which the gold would be unknowable.

Metrics (:func:`score`): intent accuracy and slot micro-F1 over ``(name, value)`` pairs.

Example:
    >>> data = generate(500, seed=0)
    >>> len(data), data == generate(500, seed=0)
    (500, True)
    >>> generate(1, seed=1, noise=CLEAN)[0]
    Utterance(text='CHARMIE follow Grace.', intent='follow_me', slots={'user': 'Grace'})
"""

from __future__ import annotations

import logging
import re
from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import NamedTuple

import numpy as np

from airis.core.checks import require_finite, require_int
from airis.errors import InputError
from airis.service_robot.speech import DEFAULT_VOCABULARY, Parse, Vocabulary

logger = logging.getLogger(__name__)

__all__ = [
    "CLEAN",
    "FILLERS",
    "HOMOPHONES",
    "PROTECTED",
    "TEMPLATES",
    "WAKE_VARIANTS",
    "NoiseRates",
    "SpeechMetrics",
    "Utterance",
    "generate",
    "misspell",
    "score",
]

#: Sentence templates per intent; ``{slot}`` is drawn from the vocabulary, ``{slot=value}``
#: is fixed. ``none`` sentences carry the wake word but ask for nothing the robot does.
TEMPLATES: dict[str, tuple[str, ...]] = {
    "carry_bag": (
        "carry this {object=bag} to the {room}",
        "please carry my {object=bag} to the {room}",
        "carry the {object=bag} to the {place}",
        "can you carry this {object=bag} for me",
        "help me carry the {object=bag} to {user}",
        "carry my {object=bag}",
    ),
    "find_and_bring": (
        "bring me the {object} from the {room}",
        "bring the {object} from the {place}",
        "can you find the {object} and bring it to me",
        "fetch the {object} from the {room}",
        "please get me the {object}",
        "find the {object} in the {room} and bring it to {user}",
        "bring the {object} to {user}",
        "grab the {object} from the {place} please",
    ),
    "check_patients": (
        "check on the patients",
        "go and check the patients",
        "check on {user}",
        "check on {user} in the {room}",
        "patrol the rooms and check on the patients",
        "check the patients in the {room}",
    ),
    "store_groceries": (
        "store the groceries",
        "put the groceries away",
        "store the groceries in the {place}",
        "help me store the shopping",
        "put the shopping in the {place}",
        "store these groceries in the {room}",
    ),
    "clean_up": (
        "clean up the {room}",
        "tidy up the {room}",
        "clean the {place}",
        "please tidy the {room}",
        "clear the {place}",
        "clean up this mess",
    ),
    "follow_me": (
        "follow me",
        "follow me to the {room}",
        "come with me",
        "follow {user}",
        "please follow me",
        "come with me to the {room}",
    ),
    "lay_table": (
        "lay the table",
        "set the table",
        "set the table for dinner",
        "lay the table for {user}",
        "please set the table for us",
        "lay the {place=dining table}",
    ),
    "stop": (
        "stop",
        "stop right now",
        "halt",
        "cancel that",
        "stop what you are doing",
        "please stop",
    ),
    "yes": ("yes", "yes please", "yeah", "correct", "that is right", "sure", "yes do it"),
    "no": ("no", "no thanks", "nope", "that is wrong", "no that is not it", "no do not"),
    "none": ("hello", "how are you", "what time is it", "tell me a joke", "good morning"),
}
#: Wake phrases a command starts with.
WAKE_PHRASES: tuple[str, ...] = ("CHARMIE,", "Hey CHARMIE,", "CHARMIE")
#: How a recogniser mishears "CHARMIE" (sound-alikes, one split in two words).
WAKE_VARIANTS: tuple[str, ...] = (
    "charmy",
    "sharmie",
    "charmey",
    "char me",
    "sharmy",
    "charmi",
    "charme",
    "tcharmie",
)
#: Homophones a recogniser confuses (function words and a few slot words).
HOMOPHONES: dict[str, tuple[str, ...]] = {
    "to": ("two", "too"),
    "for": ("four",),
    "right": ("write", "rite"),
    "no": ("know",),
    "hall": ("haul",),
    "plate": ("plait",),
    "knife": ("nife",),
    "the": ("a", "da"),
    "me": ("mi",),
    "in": ("inn",),
    "bowl": ("bole",),
    "towel": ("towl",),
    "sure": ("shore",),
}
#: Filler words inserted by hesitant speech.
FILLERS: tuple[str, ...] = ("uh", "um", "er", "hmm", "well", "so", "like", "actually")
#: Cue words never dropped (the actions; see the module docstring).
PROTECTED: frozenset[str] = frozenset(
    "carry bring fetch find grab get check patients patrol store groceries shopping clean "
    "tidy clear mess follow come lay set table stop halt cancel yes yeah correct right sure "
    "no nope wrong not".split()
)
_OTHER_NAMES: tuple[str, ...] = ("Mom", "Dad", "honey", "Peter", "guys")
_SLOT = re.compile(r"\{(user|room|object|place)(?:=([^}]+))?\}")
# phonetic misspelling rules: (pattern, replacement) applied at one random match
_MISSPELL_RULES: tuple[tuple[str, str], ...] = (
    ("ee", "i"),
    ("ie", "y"),
    ("y$", "ie"),
    ("ph", "f"),
    ("ck", "k"),
    ("c(?=[aou])", "k"),
    ("k", "c"),
    ("s", "z"),
    ("([bdfglmnprt])\\1", "\\1"),
    ("(?<=[aeiou])([lmnprt])(?=[aeiou])", "\\1\\1"),
    ("e$", ""),
    ("(?<=[^aeiou])$", "e"),
    ("a", "e"),
    ("e", "i"),
    ("i", "e"),
    ("o", "u"),
    ("u", "o"),
    ("room$", " room"),
    (" room$", "room"),
    ("ing", "in"),
)


@dataclass(frozen=True)
class NoiseRates:
    """ASR-like noise, each a probability in [0, 1].

    Attributes:
        wake_substitution: per command, the wake word becomes a :data:`WAKE_VARIANTS` one.
        slot_substitution: per slot word, a phonetic misspelling (:func:`misspell`).
        homophone: per word with an entry in :data:`HOMOPHONES`, a homophone.
        word_drop: per unprotected word, dropped.
        filler: per sentence, one filler inserted (tried twice).
        case_loss: per sentence, all lower case.
        punctuation_loss: per sentence, no punctuation.
        unaddressed: per command, not addressed to the robot (gold ``"none"``).

    Raises:
        InputError: a rate outside [0, 1].
    """

    wake_substitution: float = 0.3
    slot_substitution: float = 0.2
    homophone: float = 0.15
    word_drop: float = 0.05
    filler: float = 0.25
    case_loss: float = 0.5
    punctuation_loss: float = 0.5
    unaddressed: float = 0.05

    def __post_init__(self) -> None:
        for f in fields(self):
            require_finite(f.name, getattr(self, f.name), lo=0.0, hi=1.0)


#: No noise and every command addressed to the robot.
CLEAN = NoiseRates(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


class Utterance(NamedTuple):
    """One synthetic sentence: the recogniser's text and its gold labels."""

    text: str
    intent: str
    slots: dict[str, str]


class SpeechMetrics(NamedTuple):
    """Intent accuracy and slot micro-averaged precision, recall and F1 (all in [0, 1])."""

    intent_accuracy: float
    slot_precision: float
    slot_recall: float
    slot_f1: float
    n: int


def misspell(word: str, rng: np.random.Generator) -> str:
    """``word`` with one phonetic misspelling (vowel, voicing, doubling, split), if any applies.

    Example:
        >>> misspell("kitchen", np.random.default_rng(4))
        'kitchin'
    """
    options = [(p, r) for p, r in _MISSPELL_RULES if re.search(p, word)]
    while options:
        p, r = options.pop(int(rng.integers(len(options))))
        matches = list(re.finditer(p, word))
        m = matches[int(rng.integers(len(matches)))]
        out = word[: m.start()] + m.expand(r) + word[m.end() :]
        if out != word and len(out.replace(" ", "")) >= 2:
            return out
    return word


def _fill(template: str, vocabulary: Vocabulary, rng: np.random.Generator):
    """Words of the filled template as (word, is_slot) pairs, and the gold slots."""
    pools = {
        "user": vocabulary.users,
        "room": vocabulary.rooms,
        "object": tuple(o for o in vocabulary.objects if o != "bag") or vocabulary.objects,
        "place": vocabulary.places,
    }
    slots: dict[str, str] = {}
    words: list[tuple[str, bool]] = []
    pos = 0
    for m in _SLOT.finditer(template):
        words += [(w, False) for w in template[pos : m.start()].split()]
        name, fixed = m.group(1), m.group(2)
        if fixed is None:
            if not pools[name]:
                raise InputError(f"the vocabulary has no {name}s for a template", param=name)
            fixed = pools[name][int(rng.integers(len(pools[name])))]
        elif fixed not in getattr(vocabulary, f"{name}s"):
            words += [(w, False) for w in fixed.split()]  # not a keyword of this world
            pos = m.end()
            continue
        slots[name] = fixed
        words += [(w, True) for w in fixed.split()]
        pos = m.end()
    words += [(w, False) for w in template[pos:].split()]
    return words, slots


def _noisy(words: list[tuple[str, bool]], noise: NoiseRates, rng: np.random.Generator):
    out: list[str] = []
    for w, is_slot in words:
        if w in HOMOPHONES and rng.random() < noise.homophone:
            choices = HOMOPHONES[w]
            w = choices[int(rng.integers(len(choices)))]
        elif is_slot and rng.random() < noise.slot_substitution:
            w = misspell(w, rng)
        elif not is_slot and w not in PROTECTED and rng.random() < noise.word_drop:
            continue
        out.append(w)
    for _ in range(2):
        if rng.random() < noise.filler:
            out.insert(int(rng.integers(len(out) + 1)), FILLERS[int(rng.integers(len(FILLERS)))])
    return out


def _one(
    intent: str, vocabulary: Vocabulary, noise: NoiseRates, rng: np.random.Generator
) -> Utterance:
    templates = TEMPLATES[intent]
    words, slots = _fill(templates[int(rng.integers(len(templates)))], vocabulary, rng)
    body = _noisy(words, noise, rng)
    wake = WAKE_PHRASES[int(rng.integers(len(WAKE_PHRASES)))]
    if rng.random() < noise.wake_substitution:
        variant = WAKE_VARIANTS[int(rng.integers(len(WAKE_VARIANTS)))]
        wake = wake.replace("CHARMIE", variant)
    if intent not in ("yes", "no", "none") and rng.random() < noise.unaddressed:
        # not for the robot: no wake word, or another person's name
        other = _OTHER_NAMES[int(rng.integers(len(_OTHER_NAMES)))]
        wake = "" if rng.random() < 0.5 else f"{other},"
        intent, slots = "none", {}
    if intent == "none":
        slots = {}
    sentence = " ".join(body)
    sentence = sentence[:1].upper() + sentence[1:] if not wake else sentence
    for name in vocabulary.users:
        sentence = re.sub(rf"\b{re.escape(name.lower())}\b", name, sentence)
    end = "?" if body[:2] == ["can", "you"] or body[:1] == ["how"] else "."
    text = f"{wake} {sentence}{end}".strip()
    if rng.random() < noise.case_loss:
        text = text.lower()
    if rng.random() < noise.punctuation_loss:
        text = re.sub(r"[,.?!]", "", text)
    return Utterance(text, intent, slots)


def generate(
    n: int = 500,
    seed: int = 0,
    *,
    vocabulary: Vocabulary = DEFAULT_VOCABULARY,
    noise: NoiseRates = NoiseRates(),
) -> list[Utterance]:
    """``n`` seeded utterances, intents drawn uniformly from :data:`TEMPLATES`.

    Args:
        n: number of utterances (≥ 1).
        seed: seed of ``np.random.default_rng``.
        vocabulary: the names filling the slots.
        noise: the ASR-like noise rates (:data:`CLEAN` for none).

    Returns:
        The utterances; the same arguments give the same list.

    Raises:
        InputError: ``n`` < 1, a negative seed, or a vocabulary without names for a slot.
    """
    n = require_int("n", n, lo=1)
    seed = require_int("seed", seed, lo=0)
    rng = np.random.default_rng(seed)
    intents = tuple(TEMPLATES)
    return [
        _one(intents[int(rng.integers(len(intents)))], vocabulary, noise, rng) for _ in range(n)
    ]


def score(gold: Sequence[Utterance], predicted: Sequence[Parse]) -> SpeechMetrics:
    """Intent accuracy and slot micro-F1 of ``predicted`` against ``gold``.

    A slot counts as correct when its name and value both match; precision, recall and F1
    are 1 when there is nothing to find and nothing was found.

    Example:
        >>> g = [Utterance("", "stop", {}), Utterance("", "clean_up", {"room": "hall"})]
        >>> score(g, [Parse("stop"), Parse("clean_up", {"room": "bedroom"})])
        SpeechMetrics(intent_accuracy=1.0, slot_precision=0.0, slot_recall=0.0, slot_f1=0.0, n=2)
    """
    if len(gold) != len(predicted):
        raise ValueError(f"{len(gold)} gold utterances but {len(predicted)} predictions")
    if not gold:
        raise ValueError("nothing to score")
    correct = sum(g.intent == p.intent for g, p in zip(gold, predicted, strict=True))
    tp = n_pred = n_gold = 0
    for g, p in zip(gold, predicted, strict=True):
        gs, ps = set(g.slots.items()), set(p.slots.items())
        tp, n_pred, n_gold = tp + len(gs & ps), n_pred + len(ps), n_gold + len(gs)
    precision = tp / n_pred if n_pred else float(n_gold == 0)
    recall = tp / n_gold if n_gold else float(n_pred == 0)
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    return SpeechMetrics(correct / len(gold), precision, recall, f1, len(gold))
