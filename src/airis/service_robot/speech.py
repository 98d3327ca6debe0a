"""Speech as text: the wake word "CHARMIE", keyword slots and a confirmation turn.

Paper 03 (Ribeiro et al., CHARMIE), Sec. 2.2.4: the robot hears English through CMU Sphinx,
"recognises sequences of keywords from the human" (names of its users, rooms, objects and
actions), "confirms if the information received is correct by asking the user", and
"every sentence a user says to the robot must start with the word CHARMIE". Issue 14
item 8 takes the recogniser's output as text; the paper gives no algorithm, so this one is
ours:

* text is lower-cased, stripped of punctuation and split into words;
* the wake word must be among the first :data:`WAKE_WINDOW` words (one or two words joined,
  so an ASR split "char me" counts; ``process.extractOne`` with :func:`similarity` as
  scorer) with :func:`similarity` ≥ :data:`WAKE_CUTOFF`; without it the intent is
  ``"none"`` (the sentence is not for the robot);
* every match is scored by :func:`similarity`, the mean of rapidfuzz's ``fuzz.ratio`` on
  the spelling and on a small phonetic key (:func:`phonetic_key`, Soundex-like), less a
  penalty when the syllable counts differ, so
  "sharmie", "charmy" and "kitchin" pass while "up" does not become "cup";
* slots: the phrases of a caller-given :class:`Vocabulary` (users, rooms, objects, places;
  multi-word phrases matched against word n-grams of the same length ± 1 that neither
  start nor end with one of :data:`STOPWORDS`) are found with ``rapidfuzz.process.cdist``
  (spelling and key matrices) above :data:`SLOT_CUTOFF`; overlaps are resolved greedily,
  best score first, at most one value per slot (``user``, ``room``, ``object``, ``place``);
* actions: each intent has cue words (:data:`INTENT_CUES`, matched against the words left
  over by the slots, above :data:`CUE_CUTOFF`); a chore's or ``stop``'s cues outrank
  ``yes``/``no``; with no cue a found object means ``find_and_bring``;
* the confirmation question (:func:`confirmation`) repeats intent and slots back, and
  :func:`confirm_reply` reads the answer (no wake word needed in that turn).

ERRATA 03 has no speech entry; the paper gives no speech numbers (our metrics are intent
accuracy and slot micro-F1 on :mod:`~airis.service_robot.utterances`).

Example:
    >>> p = parse("CHARMIE, bring me the cup from the kitchen.")
    >>> p.intent, p.slots
    ('find_and_bring', {'room': 'kitchen', 'object': 'cup'})
    >>> p.confirm
    'Do you want me to bring the cup from the kitchen?'
    >>> parse("sharmie clean up the livin room").slots
    {'room': 'living room'}
    >>> parse("bring me the cup").intent  # no wake word
    'none'
    >>> confirm_reply("yeah sure"), confirm_reply("no thanks"), confirm_reply("hmm")
    (True, False, None)
"""

from __future__ import annotations

import logging
import re
from dataclasses import dataclass, field

import numpy as np

from airis.core.checks import require_finite
from airis.errors import InputError

logger = logging.getLogger(__name__)

__all__ = [
    "CHORES",
    "CUE_CUTOFF",
    "DEFAULT_VOCABULARY",
    "INTENTS",
    "INTENT_CUES",
    "SLOT_CUTOFF",
    "SLOT_NAMES",
    "STOPWORDS",
    "SYLLABLE_PENALTY",
    "WAKE_CUTOFF",
    "WAKE_WINDOW",
    "WAKE_WORD",
    "Parse",
    "Vocabulary",
    "confirm_reply",
    "confirmation",
    "normalize",
    "parse",
    "phonetic_key",
    "similarity",
    "syllables",
    "world_vocabulary",
]

#: The word every sentence to the robot starts with (Sec. 2.2.4).
WAKE_WORD: str = "charmie"
#: The wake word must be among the first this many words (fillers such as "hey", "uh").
WAKE_WINDOW: int = 3
#: Least :func:`similarity` [0, 100] for the wake word.
WAKE_CUTOFF: float = 75.0
#: Points :func:`similarity` takes off when the syllable counts differ.
SYLLABLE_PENALTY: float = 10.0
#: Least :func:`similarity` [0, 100] for a vocabulary phrase (a slot).
SLOT_CUTOFF: float = 80.0
#: Least :func:`similarity` [0, 100] for an intent's cue word.
CUE_CUTOFF: float = 80.0
#: The chores of Sec. 3 (issue 14 item 7) and ``stop``.
CHORES: tuple[str, ...] = (
    "carry_bag",
    "find_and_bring",
    "check_patients",
    "store_groceries",
    "clean_up",
    "follow_me",
    "lay_table",
    "stop",
)
#: Every intent: the chores, the confirmation answers and ``none`` (not for the robot).
INTENTS: tuple[str, ...] = (*CHORES, "yes", "no", "none")
#: Slot names, in the order they are reported.
SLOT_NAMES: tuple[str, ...] = ("user", "room", "object", "place")
#: Function words that never start or end a slot phrase ("for" is not "fork").
STOPWORDS: frozenset[str] = frozenset(
    "a an the to too two for four in on of off up it is and from with my me mi this that "
    "you your please at by into".split()
)
#: Cue words of each intent (the paper's "actions"), matched fuzzily word by word.
INTENT_CUES: dict[str, tuple[str, ...]] = {
    "carry_bag": ("carry", "bags", "luggage"),
    "find_and_bring": ("bring", "fetch", "find", "grab", "get"),
    "check_patients": ("check", "patients", "patient", "patrol"),
    "store_groceries": ("store", "groceries", "grocery", "shopping"),
    "clean_up": ("clean", "tidy", "clear", "mess"),
    "follow_me": ("follow", "come"),
    "lay_table": ("lay", "set", "table", "dinner"),
    "stop": ("stop", "halt", "cancel", "freeze"),
    "yes": ("yes", "yeah", "yep", "correct", "right", "sure", "affirmative"),
    "no": ("no", "nope", "wrong", "not", "negative"),
}

_NON_WORD = re.compile(r"[^a-z0-9' ]+")
# ordered rewrite rules of the phonetic key (digraphs first)
_KEY_RULES: tuple[tuple[str, str], ...] = (
    ("x", "ks"),
    ("tch", "x"),
    ("ch", "x"),
    ("sh", "x"),
    ("ph", "f"),
    ("ck", "k"),
    ("gh", ""),
    ("th", "0"),
    ("wr", "r"),
    ("kn", "n"),
    ("q", "k"),
)
_VOICING = str.maketrans({"b": "p", "d": "t", "g": "k", "v": "f", "z": "s"})


def normalize(text: str) -> list[str]:
    """The words of ``text``: lower case, punctuation removed (apostrophes dropped)."""
    return _NON_WORD.sub(" ", text.lower()).replace("'", "").split()


def phonetic_key(word: str) -> str:
    """A Soundex-like key: digraphs merged, c → k or s, voicing merged, vowels dropped.

    A leading vowel is kept as ``a``; later vowels and ``h``, ``w``, ``y`` are dropped and
    repeated letters collapsed.

    Example:
        >>> phonetic_key("charmie"), phonetic_key("sharmy"), phonetic_key("cup")
        ('xrm', 'xrm', 'kp')
    """
    s = re.sub(r"[^a-z]", "", word.lower())
    if not s:
        return ""
    if s.startswith("kn") or s.startswith("wr"):
        s = s[1:]
    for a, b in _KEY_RULES:
        s = s.replace(a, b)
    s = re.sub(r"c(?=[eiy]|$)", "s", s).replace("c", "k").translate(_VOICING)
    if not s:
        return ""
    head = "a" if s[0] in "aeiouy" else s[0]
    tail = re.sub(r"[aeiouyhw]", "", s[1:])
    return re.sub(r"(.)\1+", r"\1", head + tail)


def syllables(word: str) -> int:
    """Vowel groups in ``word``, a silent final ``e`` not counted (at least 1).

    Example:
        >>> syllables("towel"), syllables("tell"), syllables("grace")
        (2, 1, 1)
    """
    s = re.sub(r"[^a-z]", "", word.lower())
    s = re.sub(r"(?<=[^aeiouy])e$", "", s) if len(s) > 2 else s
    return max(1, len(re.findall(r"[aeiouy]+", s)))


def similarity(a: str, b: str, **_kwargs) -> float:
    """Mean of ``fuzz.ratio`` on the spellings and on the :func:`phonetic_key` [0, 100].

    Spaces are ignored, so "bed room" equals "bedroom"; :data:`SYLLABLE_PENALTY` is taken
    off when the :func:`syllables` counts differ ("tell" is not "towel"). Usable as a
    rapidfuzz scorer.

    Example:
        >>> round(similarity("kitchin", "kitchen"), 1), similarity("up", "cup")
        (92.9, 65.0)
    """
    from rapidfuzz import fuzz

    a2, b2 = a.replace(" ", ""), b.replace(" ", "")
    mean = 0.5 * (fuzz.ratio(a2, b2) + fuzz.ratio(phonetic_key(a2), phonetic_key(b2)))
    return max(0.0, mean - SYLLABLE_PENALTY * (syllables(a2) != syllables(b2)))


def _tuple_of_words(name: str, values) -> tuple[str, ...]:
    if isinstance(values, str):
        raise InputError("must be a list of names, got a string", param=name)
    out = tuple(values)
    for v in out:
        if not isinstance(v, str) or not normalize(v):
            raise InputError(f"names must be non-empty words, got {v!r}", param=name)
    keys = [" ".join(normalize(v)) for v in out]
    if len(set(keys)) != len(keys):
        raise InputError("names must be unique", param=name)
    return out


@dataclass(frozen=True)
class Vocabulary:
    """The keywords the robot knows, filled by the caller from its world.

    Attributes:
        users: people's names (slot ``user``), e.g. ``("Alice", "Bob")``.
        rooms: room names (slot ``room``), e.g. ``("kitchen", "living room")``.
        objects: object names (slot ``object``), e.g. ``("cup", "bag")``.
        places: furniture and placement locations (slot ``place``), e.g. ``("shelf",)``.

    Raises:
        InputError: a name is empty or not a string, or one list repeats a name.
    """

    users: tuple[str, ...] = ()
    rooms: tuple[str, ...] = ()
    objects: tuple[str, ...] = ()
    places: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        for name in ("users", "rooms", "objects", "places"):
            object.__setattr__(self, name, _tuple_of_words(name, getattr(self, name)))

    def entries(self) -> list[tuple[str, str]]:
        """Every ``(slot name, phrase)``, users first."""
        return [
            (slot, v)
            for slot, values in zip(
                SLOT_NAMES, (self.users, self.rooms, self.objects, self.places), strict=True
            )
            for v in values
        ]


#: The apartment of issue 14 item 1 (kitchen, living room, bedroom, bathroom, hall).
DEFAULT_VOCABULARY = Vocabulary(
    users=("Alice", "Bob", "Carol", "Daniel", "Emma", "Frank", "Grace", "Henry"),
    rooms=("kitchen", "living room", "bedroom", "bathroom", "hall"),
    objects=(
        "cup",
        "plate",
        "fork",
        "spoon",
        "knife",
        "bottle",
        "apple",
        "bag",
        "glass",
        "bowl",
        "remote",
        "book",
        "phone",
        "towel",
        "medicine",
    ),
    places=(
        "dining table",
        "counter",
        "sofa",
        "bed",
        "shelf",
        "cabinet",
        "fridge",
        "desk",
        "sink",
        "nightstand",
    ),
)


@dataclass(frozen=True)
class Parse:
    """What the robot understood from one sentence.

    Attributes:
        intent: one of :data:`INTENTS`.
        slots: slot name (:data:`SLOT_NAMES`) → the vocabulary's phrase.
        confidence: the weakest match score (wake word, cue, slots) / 100, in [0, 1];
            for ``"none"`` without a wake word, 1 − the best wake score / 100.
        confirm: the confirmation question, ``""`` for ``yes``, ``no`` and ``none``.

    Raises:
        ValueError: an unknown intent or slot name (a programmer error).
    """

    intent: str
    slots: dict[str, str] = field(default_factory=dict)
    confidence: float = 1.0
    confirm: str = ""

    def __post_init__(self) -> None:
        if self.intent not in INTENTS:
            raise ValueError(f"unknown intent {self.intent!r}")
        if not set(self.slots) <= set(SLOT_NAMES):
            raise ValueError(f"unknown slots {sorted(set(self.slots) - set(SLOT_NAMES))}")
        object.__setattr__(self, "confidence", require_finite("confidence", self.confidence))


def _similarity_matrix(queries: list[str], choices: list[str]) -> np.ndarray:
    """:func:`similarity` of every query with every choice, (len(queries), len(choices))."""
    from rapidfuzz import fuzz, process

    def prep(strings: list[str]) -> tuple[list[str], list[str]]:
        flat = [s.replace(" ", "") for s in strings]
        return flat, [phonetic_key(s) for s in flat]

    (q, qk), (c, ck) = prep(queries), prep(choices)
    spelled = process.cdist(q, c, scorer=fuzz.ratio, dtype=np.float64)
    keyed = process.cdist(qk, ck, scorer=fuzz.ratio, dtype=np.float64)
    differ = np.array([syllables(s) for s in q])[:, None] != np.array([syllables(s) for s in c])
    return np.maximum(0.0, 0.5 * (spelled + keyed) - SYLLABLE_PENALTY * differ)


def _find_wake(words: list[str]) -> tuple[float, int]:
    """Best wake-word score in the first words and the index of the first word after it."""
    from rapidfuzz import process

    spans = [
        (i, n) for i in range(min(WAKE_WINDOW, len(words))) for n in (1, 2) if i + n <= len(words)
    ]
    grams = [" ".join(words[i : i + n]) for i, n in spans]
    hit = process.extractOne(WAKE_WORD, grams, scorer=similarity, score_cutoff=0.0)
    if hit is None:
        return 0.0, 0
    i, n = spans[hit[2]]
    return float(hit[1]), i + n


def _find_slots(words: list[str], vocabulary: Vocabulary) -> tuple[dict[str, str], set[int], list]:
    """Slots found in ``words``: (slots, indices of the words used, their scores)."""
    entries = vocabulary.entries()
    if not entries or not words:
        return {}, set(), []
    phrases = [" ".join(normalize(p)) for _, p in entries]
    lengths = np.array([len(p.split()) for p in phrases])
    spans = [
        (i, n)
        for n in range(1, int(lengths.max()) + 2)
        for i in range(len(words) - n + 1)
        if words[i] not in STOPWORDS and words[i + n - 1] not in STOPWORDS
    ]
    if not spans:
        return {}, set(), []
    grams = [" ".join(words[i : i + n]) for i, n in spans]
    scores = _similarity_matrix(grams, phrases)
    scores[scores < SLOT_CUTOFF] = 0.0
    n_span = np.array([n for _, n in spans])
    # a phrase of k words is matched by n-grams of k - 1, k or k + 1 words only
    scores = np.where(np.abs(n_span[:, None] - lengths[None, :]) <= 1, scores, 0.0)
    candidates = sorted(
        (
            (float(scores[g, e]), spans[g][1], -spans[g][0], g, e)
            for g, e in zip(*np.nonzero(scores), strict=True)
        ),
        reverse=True,
    )
    slots: dict[str, str] = {}
    used: set[int] = set()
    kept = []
    for score, _, neg_start, g, e in candidates:
        slot, value = entries[e]
        start = -neg_start
        span = set(range(start, start + spans[g][1]))
        if slot in slots or span & used:
            continue
        slots[slot] = value
        used |= span
        kept.append(score)
    return {s: slots[s] for s in SLOT_NAMES if s in slots}, used, kept


def _cue_scores(words: list[str]) -> dict[str, float]:
    """Best cue score of each intent over ``words`` (0 below :data:`CUE_CUTOFF`)."""
    cues = [(intent, cue) for intent, group in INTENT_CUES.items() for cue in group]
    out = dict.fromkeys(INTENT_CUES, 0.0)
    if not words:
        return out
    best = _similarity_matrix(words, [c for _, c in cues]).max(axis=0)
    for (intent, _), score in zip(cues, best, strict=True):
        if score >= CUE_CUTOFF:
            out[intent] = max(out[intent], float(score))
    return out


def _the(vocabulary_slot: str, value: str) -> str:
    return value if vocabulary_slot == "user" else f"the {value}"


def confirmation(intent: str, slots: dict[str, str]) -> str:
    """The question that repeats ``intent`` and ``slots`` back to the user.

    Example:
        >>> confirmation("clean_up", {"room": "bedroom"})
        'Do you want me to clean up the bedroom?'
    """
    if intent not in INTENTS:
        raise ValueError(f"unknown intent {intent!r}")
    user, room, obj, place = (slots.get(s) for s in SLOT_NAMES)
    where = f"the {place}" if place else (f"the {room}" if room else "")
    if place and room:
        where = f"the {place} in the {room}"
    to_user = f" to {user}" if user else ""
    if intent == "carry_bag":
        dest = f" to {where}" if where else to_user
        body = f"carry the {obj or 'bag'}{dest}"
    elif intent == "find_and_bring":
        body = f"bring the {obj}" if obj else "bring something"
        body += (f" from {where}" if where else "") + to_user
    elif intent == "check_patients":
        body = f"check on {user}" if user else "check on the patients"
        body += f" in {where}" if where else ""
    elif intent == "store_groceries":
        body = "store the groceries" + (f" in {where}" if where else "")
    elif intent == "clean_up":
        body = "clean up" + (f" {where}" if where else "")
    elif intent == "follow_me":
        body = f"follow {user}" if user else "follow you"
        body += f" to {where}" if where else ""
    elif intent == "lay_table":
        body = "lay the table" + (f" for {user}" if user else "")
    elif intent == "stop":
        body = "stop"
    else:
        return ""
    return f"Do you want me to {body}?"


def parse(
    text: str, vocabulary: Vocabulary = DEFAULT_VOCABULARY, *, require_wake: bool = True
) -> Parse:
    """Intent, slots and the confirmation question of one recognised sentence.

    Args:
        text: the recogniser's text (any case and punctuation).
        vocabulary: the keywords to match (users, rooms, objects, places).
        require_wake: the sentence must start with the wake word (Sec. 2.2.4); ``False``
            only in the confirmation turn, where the robot has just asked.

    Returns:
        The :class:`Parse`; intent ``"none"`` without the wake word or without any cue
        or object.
    """
    if not isinstance(text, str):
        raise InputError(f"must be text, got {type(text).__name__}", param="text")
    words = normalize(text)
    wake, end = _find_wake(words)
    if wake < WAKE_CUTOFF:
        if require_wake:
            logger.debug("no wake word in %r (best %.1f)", text, wake)
            return Parse("none", {}, 1.0 - wake / 100.0)
        end, wake = 0, 100.0
    rest = words[end:]
    slots, used, slot_scores = _find_slots(rest, vocabulary)
    cues = _cue_scores([w for i, w in enumerate(rest) if i not in used])
    chores = {k: v for k, v in cues.items() if k in CHORES and v > 0.0}
    if chores:
        intent = max(chores, key=lambda k: (chores[k], -CHORES.index(k)))
        cue = chores[intent]
    elif cues["yes"] > 0.0 or cues["no"] > 0.0:
        intent = "yes" if cues["yes"] > cues["no"] else "no"
        cue = cues[intent]
    elif "object" in slots:
        intent, cue = "find_and_bring", SLOT_CUTOFF  # an object alone: "the cup, please"
    else:
        return Parse("none", {}, wake / 100.0)
    if intent in ("yes", "no", "stop"):
        slots, slot_scores = {}, []
    confidence = min([wake, cue, *slot_scores]) / 100.0
    return Parse(intent, slots, confidence, confirmation(intent, slots))


def confirm_reply(text: str) -> bool | None:
    """The answer to a confirmation question: ``True`` yes, ``False`` no, ``None`` unclear.

    The wake word is not needed (the robot has just asked); the better cue match wins
    and "no" wins a tie ("no, not right").
    """
    if not isinstance(text, str):
        raise InputError(f"must be text, got {type(text).__name__}", param="text")
    words = normalize(text)
    wake, end = _find_wake(words)
    cues = _cue_scores(words[end:] if wake >= WAKE_CUTOFF else words)
    if cues["yes"] == 0.0 and cues["no"] == 0.0:
        return None
    return bool(cues["yes"] > cues["no"])


def world_vocabulary(world, extra_users: tuple[str, ...] = ()) -> tuple[Vocabulary, dict[str, str]]:
    """The keywords of a :class:`~airis.service_robot.world.World`: its people (and
    ``extra_users``) as users, its rooms, objects and places, underscores read as spaces
    (``living_room`` → "living room").

    Returns:
        (the :class:`Vocabulary`, phrase → the world's name, for each slot value).
    """
    names: dict[str, str] = {}

    def phrases(items) -> tuple[str, ...]:
        out: dict[str, str] = {}
        for name in items:
            phrase = str(name).replace("_", " ").strip()
            key = " ".join(normalize(phrase))
            if key and key not in out:
                out[key] = phrase
                names.setdefault(phrase, str(name))
        return tuple(out.values())

    vocab = Vocabulary(
        users=phrases([*(p.name for p in world.people), *extra_users]),
        rooms=phrases(r.name for r in world.rooms),
        objects=phrases(o.name for o in world.objects),
        places=phrases(p.name for p in world.places),
    )
    return vocab, names
