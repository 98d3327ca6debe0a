"""Tests of airis.service_robot.speech and its peer (paper 03, Sec. 2.2.4; issue 14 item 8).

References: hand-labelled sentences (exact intent, slots and question), the wake-word rule
of Sec. 2.2.4, the seeded noisy set of airis.service_robot.utterances with its gold labels,
and the TF-IDF + linear SVM peer (speech_peer) on the same set.
"""

from __future__ import annotations

import pytest

from airis.errors import InputError
from airis.service_robot.speech import (
    DEFAULT_VOCABULARY,
    INTENTS,
    Parse,
    Vocabulary,
    confirm_reply,
    confirmation,
    parse,
    phonetic_key,
    similarity,
)
from airis.service_robot.utterances import generate, score

EXAMPLES = [
    (
        "CHARMIE, bring me the cup from the kitchen.",
        "find_and_bring",
        {"room": "kitchen", "object": "cup"},
        "Do you want me to bring the cup from the kitchen?",
    ),
    (
        "charmy carry this bag to the bed room",
        "carry_bag",
        {"room": "bedroom", "object": "bag"},
        "Do you want me to carry the bag to the bedroom?",
    ),
    (
        "sharmie clean up the livin room",
        "clean_up",
        {"room": "living room"},
        "Do you want me to clean up the living room?",
    ),
    (
        "Hey char me, lay the table for Alice",
        "lay_table",
        {"user": "Alice"},
        "Do you want me to lay the table for Alice?",
    ),
    (
        "charmie check on alis in the bathrom",
        "check_patients",
        {"user": "Alice", "room": "bathroom"},
        "Do you want me to check on Alice in the bathroom?",
    ),
    (
        "CHARMIE put the groceries away in the fridge",
        "store_groceries",
        {"place": "fridge"},
        "Do you want me to store the groceries in the fridge?",
    ),
    (
        "CHARMIE follow me to the haul",
        "follow_me",
        {"room": "hall"},
        "Do you want me to follow you to the hall?",
    ),
    (
        "charmie fetch the bottel from the dining table and bring it to Bob",
        "find_and_bring",
        {"user": "Bob", "object": "bottle", "place": "dining table"},
        "Do you want me to bring the bottle from the dining table to Bob?",
    ),
    ("CHARMIE, stop right now!", "stop", {}, "Do you want me to stop?"),
    ("uh charmie set the table for dinner", "lay_table", {}, "Do you want me to lay the table?"),
    ("CHARMIE yes do it now", "yes", {}, ""),
    ("charmie no that is not it", "no", {}, ""),
    ("CHARMIE, what time is it?", "none", {}, ""),
    ("charmie tell me a joke", "none", {}, ""),  # "tell" is not "towel"
]


@pytest.mark.parametrize(("text", "intent", "slots", "question"), EXAMPLES)
def test_parse_examples(text, intent, slots, question):
    p = parse(text)
    assert (p.intent, p.slots, p.confirm) == (intent, slots, question)
    assert 0.0 <= p.confidence <= 1.0


@pytest.mark.parametrize(
    "text",
    [
        "bring me the cup from the kitchen",  # no wake word
        "Bob, bring me the cup from the kitchen",  # someone else addressed
        "please bring me the cup charmie",  # the wake word must come first
        "charles, bring me the cup",  # a name like it is not enough
        "",
    ],
)
def test_wake_word_required(text):
    p = parse(text)
    assert (p.intent, p.slots, p.confirm) == ("none", {}, "")


def test_wake_word_optional_in_the_confirmation_turn():
    assert parse("bring me the cup", require_wake=False).intent == "find_and_bring"
    assert parse("yes please", require_wake=False).intent == "yes"


@pytest.mark.parametrize(
    ("text", "answer"),
    [
        ("yes", True),
        ("Yeah, sure.", True),
        ("that is correct", True),
        ("charmie yes do it now", True),  # "now" is not "no"
        ("no thanks", False),
        ("nope", False),
        ("know", False),  # the recogniser's homophone
        ("no, not right", False),  # a tie goes to no
        ("hmm", None),
        ("", None),
    ],
)
def test_confirm_reply(text, answer):
    assert confirm_reply(text) is answer


def test_vocabulary_from_the_caller():
    nursing = Vocabulary(
        users=("Mrs Silva", "Joao"),
        rooms=("patient room 1", "patient room 2", "corridor"),
        objects=("water",),
        places=("bed",),
    )
    p = parse("CHARMIE check on mrs silvia in patient room 2", nursing)
    assert (p.intent, p.slots) == (
        "check_patients",
        {"user": "Mrs Silva", "room": "patient room 2"},
    )
    # the apartment's words are unknown here
    assert parse("CHARMIE bring the cup from the kitchen", nursing).slots == {}


@pytest.mark.parametrize(
    "kwargs",
    [{"rooms": ("kitchen", "")}, {"users": "Alice"}, {"objects": ("cup", "Cup")}, {"places": (3,)}],
)
def test_vocabulary_rejects_bad_names(kwargs):
    with pytest.raises(InputError):
        Vocabulary(**kwargs)


def test_parse_rejects_bad_values():
    with pytest.raises(InputError, match="text"):
        parse(None)
    with pytest.raises(ValueError):
        Parse("dance")
    with pytest.raises(ValueError):
        Parse("stop", {"colour": "red"})


def test_every_chore_has_a_question():
    for intent in INTENTS:
        q = confirmation(intent, {})
        assert (q == "") == (intent in ("yes", "no", "none"))
        assert q == "" or (q.startswith("Do you want me to ") and q.endswith("?"))


def test_similarity_properties():
    words = ["charmie", "kitchen", "living room", "cup", "up", "tell", "towel", "alice"]
    for a in words:
        assert similarity(a, a) == 100.0
        for b in words:
            assert similarity(a, b) == pytest.approx(similarity(b, a))
    assert similarity("bed room", "bedroom") == 100.0
    assert phonetic_key("sharmy") == phonetic_key("charmie")
    assert similarity("up", "cup") < 80.0 <= similarity("cap", "cup")


@pytest.fixture(scope="module")
def noisy_set():
    return generate(500, seed=0)


def test_accuracy_on_the_noisy_set(noisy_set):
    m = score(noisy_set, [parse(u.text, DEFAULT_VOCABULARY) for u in noisy_set])
    assert m.intent_accuracy >= 0.95  # issue 14, must show
    assert m.slot_f1 >= 0.9


def test_not_worse_than_the_svm_peer(noisy_set):
    pytest.importorskip("sklearn")
    from airis.service_robot.speech_peer import SvmPeer, exact_slots

    assert exact_slots("Bring the CUP to alice, kitchen!", DEFAULT_VOCABULARY) == {
        "user": "Alice",
        "room": "kitchen",
        "object": "cup",
    }
    assert exact_slots("bring the cop", DEFAULT_VOCABULARY) == {}
    peer = SvmPeer.train(n=500, seed=1000)  # its own seeds, clean + noisy
    ours = score(noisy_set, [parse(u.text) for u in noisy_set])
    theirs = score(noisy_set, peer.parse_many([u.text for u in noisy_set]))
    assert theirs.intent_accuracy > 0.8  # a working peer
    assert ours.intent_accuracy >= theirs.intent_accuracy
    assert ours.slot_f1 >= theirs.slot_f1
