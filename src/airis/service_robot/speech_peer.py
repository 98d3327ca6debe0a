"""The speech peer of issue 14: TF-IDF + linear SVM for the intent (scikit-learn).

Paper 03 (Ribeiro et al., CHARMIE), Sec. 2.2.4 recognises keywords; issue 14's peer baseline
for item 8 is a learned intent classifier: word (1–2) and character (2–4, within words)
TF-IDF features and a ``LinearSVC``, trained on a seeded set of its own (clean plus noisy
utterances from :func:`~airis.service_robot.utterances.generate`, seeds apart from the test
set's). Slots: the peer has no fuzzy matching; a slot is a vocabulary phrase found as an
exact, case-insensitive, whole-word substring of the text (the longest first, one per slot
name). The wake word is learned, not checked: ``none`` is one of the trained classes.

Needs scikit-learn (the ``service_robot`` extra), imported when the peer is built.

Example:
    >>> peer = SvmPeer.train(n=300, seed=11)
    >>> peer.parse("CHARMIE, bring me the cup from the kitchen.").slots
    {'room': 'kitchen', 'object': 'cup'}
"""

from __future__ import annotations

import logging
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from airis.core.checks import require_int
from airis.service_robot.speech import (
    DEFAULT_VOCABULARY,
    SLOT_NAMES,
    Parse,
    Vocabulary,
    confirmation,
)
from airis.service_robot.utterances import CLEAN, NoiseRates, Utterance, generate

logger = logging.getLogger(__name__)

__all__ = ["SvmPeer", "exact_slots"]


def exact_slots(text: str, vocabulary: Vocabulary) -> dict[str, str]:
    """Slots as exact whole-word, case-insensitive substrings (longest phrase first).

    Example:
        >>> exact_slots("Bring the cup to Alice", DEFAULT_VOCABULARY)
        {'user': 'Alice', 'object': 'cup'}
    """
    low = re.sub(r"[^a-z0-9 ]+", " ", text.lower())
    slots: dict[str, str] = {}
    for slot, phrase in sorted(vocabulary.entries(), key=lambda e: -len(e[1])):
        if slot not in slots and re.search(rf"\b{re.escape(phrase.lower())}\b", low):
            slots[slot] = phrase
    return {s: slots[s] for s in SLOT_NAMES if s in slots}


def _build_pipeline() -> Any:
    try:
        from sklearn.feature_extraction.text import TfidfVectorizer
        from sklearn.pipeline import make_pipeline, make_union
        from sklearn.svm import LinearSVC
    except ImportError as exc:  # pragma: no cover - the extra is installed in CI
        raise ImportError(
            "the speech peer needs scikit-learn: pip install airis[service_robot]"
        ) from exc
    features = make_union(
        TfidfVectorizer(analyzer="word", ngram_range=(1, 2), sublinear_tf=True),
        TfidfVectorizer(analyzer="char_wb", ngram_range=(2, 4), sublinear_tf=True),
    )
    return make_pipeline(features, LinearSVC(C=1.0, random_state=0))  # liblinear shuffles: seeded


@dataclass(frozen=True)
class SvmPeer:
    """A trained TF-IDF + linear SVM intent classifier with exact-match slots.

    Attributes:
        model: the fitted scikit-learn pipeline.
        vocabulary: the phrases the slots are matched against.
    """

    model: Any
    vocabulary: Vocabulary = DEFAULT_VOCABULARY

    @classmethod
    def fit(
        cls, utterances: Sequence[Utterance], vocabulary: Vocabulary = DEFAULT_VOCABULARY
    ) -> SvmPeer:
        """Fit the classifier on ``utterances`` (text → gold intent)."""
        if not utterances:
            raise ValueError("no training utterances")
        model = _build_pipeline()
        model.fit([u.text for u in utterances], [u.intent for u in utterances])
        return cls(model, vocabulary)

    @classmethod
    def train(
        cls,
        n: int = 1000,
        seed: int = 1000,
        *,
        vocabulary: Vocabulary = DEFAULT_VOCABULARY,
        noise: NoiseRates | None = None,
    ) -> SvmPeer:
        """Fit on ``n`` clean (seed ``seed``) plus ``n`` noisy (seed ``seed + 1``) utterances."""
        n = require_int("n", n, lo=1)
        seed = require_int("seed", seed, lo=0)
        data = generate(n, seed, vocabulary=vocabulary, noise=CLEAN)
        noisy = NoiseRates() if noise is None else noise
        data += generate(n, seed + 1, vocabulary=vocabulary, noise=noisy)
        logger.debug("training the SVM peer on %d utterances", len(data))
        return cls.fit(data, vocabulary)

    def parse_many(self, texts: Sequence[str]) -> list[Parse]:
        """:class:`~airis.service_robot.speech.Parse` of each text (confidence from the margin)."""
        import numpy as np

        texts = list(texts)
        if not texts:
            return []
        margins = np.atleast_2d(self.model.decision_function(texts))
        labels = self.model.classes_[np.argmax(margins, axis=1)]
        out = []
        for text, intent, m in zip(texts, labels, margins, strict=True):
            intent = str(intent)
            slots = (
                {}
                if intent in ("yes", "no", "stop", "none")
                else exact_slots(text, self.vocabulary)
            )
            confidence = float(1.0 / (1.0 + np.exp(-np.max(m))))
            out.append(Parse(intent, slots, confidence, confirmation(intent, slots)))
        return out

    def parse(self, text: str) -> Parse:
        """The :class:`~airis.service_robot.speech.Parse` of one text."""
        return self.parse_many([text])[0]
