"""Tests of airis.service_robot.utterances (issue 14 item 8: ≥ 500 synthetic utterances).

References: the templates' own slots (clean text contains each gold phrase verbatim),
rates measured over many draws against the named noise rates, and hand-counted metrics.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from airis.errors import InputError
from airis.service_robot.speech import (
    CHORES,
    DEFAULT_VOCABULARY,
    INTENTS,
    SLOT_NAMES,
    Parse,
    Vocabulary,
)
from airis.service_robot.utterances import (
    CLEAN,
    TEMPLATES,
    WAKE_VARIANTS,
    NoiseRates,
    Utterance,
    generate,
    misspell,
    score,
)


def test_reproducible_and_seeded():
    a, b = generate(600, seed=5), generate(600, seed=5)
    assert a == b and len(a) == 600
    assert generate(600, seed=6) != a


def test_every_intent_and_valid_gold():
    assert set(TEMPLATES) == set(INTENTS)
    data = generate(500, seed=0)
    assert {u.intent for u in data} == set(INTENTS)
    vocab = dict(
        zip(
            SLOT_NAMES,
            (
                DEFAULT_VOCABULARY.users,
                DEFAULT_VOCABULARY.rooms,
                DEFAULT_VOCABULARY.objects,
                DEFAULT_VOCABULARY.places,
            ),
            strict=True,
        )
    )
    for u in data:
        assert u.intent in INTENTS
        for name, value in u.slots.items():
            assert value in vocab[name]
        if u.intent in ("none", "yes", "no", "stop"):
            assert u.slots == {}


def test_clean_text_holds_the_gold_phrases():
    for u in generate(500, seed=1, noise=CLEAN):
        assert u.text.startswith(("CHARMIE", "Hey CHARMIE"))
        for value in u.slots.values():
            assert re.search(rf"\b{re.escape(value)}\b", u.text), (u, value)


def test_noise_rates_are_the_named_ones():
    # wake word kept and every command addressed: "CHARMIE" is upper case unless case is lost
    data = generate(
        4000,
        seed=2,
        noise=NoiseRates(
            case_loss=0.3, punctuation_loss=0.6, wake_substitution=0.0, unaddressed=0.0
        ),
    )
    lower = np.mean([u.text == u.text.lower() for u in data])
    unpunct = np.mean([not re.search(r"[,.?!]", u.text) for u in data])
    assert lower == pytest.approx(0.3, abs=0.03)
    assert unpunct == pytest.approx(0.6, abs=0.03)
    data = generate(4000, seed=2, noise=NoiseRates(wake_substitution=0.4, unaddressed=0.1))
    addressed = [u.text.lower() for u in data if re.search(r"charm|sharm", u.text.lower())]
    variant = np.mean([not re.search(r"\bcharmie\b", t) for t in addressed])
    assert variant == pytest.approx(0.4, abs=0.04)
    assert all(any(v in t for v in (*WAKE_VARIANTS, "charmie")) for t in addressed)
    chores = sum(u.intent in CHORES for u in data)
    unaddressed = sum(
        u.intent == "none" and not re.search("charm|sharm", u.text.lower()) for u in data
    )
    assert unaddressed / (chores + unaddressed) == pytest.approx(0.1, abs=0.02)


def test_clean_has_no_noise():
    data = generate(300, seed=3, noise=CLEAN)
    assert all(u.text[0].isupper() and u.text[-1] in ".?" for u in data)
    assert all("," not in u.text.split()[0] or u.text.startswith("CHARMIE") for u in data)


def test_misspell():
    rng = np.random.default_rng(0)
    outs = {misspell("kitchen", rng) for _ in range(50)}
    assert "kitchen" not in outs and len(outs) > 2


def test_custom_vocabulary_and_errors():
    v = Vocabulary(users=("Ann",), rooms=("office",), objects=("mug", "bag"), places=("desk",))
    data = generate(200, seed=4, vocabulary=v, noise=CLEAN)
    assert {s for u in data for s in u.slots.values()} <= {"Ann", "office", "mug", "bag", "desk"}
    with pytest.raises(InputError, match="users"):
        generate(
            50, seed=0, vocabulary=Vocabulary(rooms=("office",), objects=("mug",), places=("desk",))
        )
    with pytest.raises(InputError, match="n"):
        generate(0)
    with pytest.raises(InputError, match="word_drop"):
        NoiseRates(word_drop=1.5)


def test_score_by_hand():
    gold = [
        Utterance("", "find_and_bring", {"object": "cup", "room": "kitchen"}),
        Utterance("", "stop", {}),
        Utterance("", "clean_up", {"room": "hall"}),
    ]
    pred = [
        Parse("find_and_bring", {"object": "cup", "room": "bedroom"}),
        Parse("no"),
        Parse("clean_up", {"room": "hall", "place": "sofa"}),
    ]
    m = score(gold, pred)
    # tp = 2 (cup, hall), predicted 4, gold 3
    assert m.intent_accuracy == pytest.approx(2 / 3)
    assert (m.slot_precision, m.slot_recall) == (pytest.approx(0.5), pytest.approx(2 / 3))
    assert m.slot_f1 == pytest.approx(2 * 0.5 * (2 / 3) / (0.5 + 2 / 3))
    assert score(gold[1:2], [Parse("stop")]).slot_f1 == 1.0
    with pytest.raises(ValueError):
        score(gold, pred[:2])
