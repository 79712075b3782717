"""How results name what ended a run: the past tense of a model's terminal event.

The can topples (its events are named ``topple``), the bicycle falls (``fall``); text for
people (summaries, legends, titles) says so, while the data keep one name for every model
(``toppled``, ``t_topple``).
"""

from __future__ import annotations

from typing import Any, Mapping

__all__ = ["EVENT_WORDS", "event_words", "result_event_words"]

#: by event name (``Event.name``): what a result says when it happened and when it did not
EVENT_WORDS: dict[str, tuple[str, str]] = {"topple": ("toppled", "did not topple"), "fall": ("fell", "did not fall")}
_DEFAULT = EVENT_WORDS["topple"]


def event_words(model: Any) -> tuple[str, str]:
    """``("toppled", "did not topple")`` for the can, ``("fell", "did not fall")`` for the
    bicycle: the words of the model's first terminal event (the can's for a model without one)."""
    names = [e.name for e in model.events() if e.terminal]
    return EVENT_WORDS.get(names[0], _DEFAULT) if names else _DEFAULT


def result_event_words(attrs: Mapping[str, Any]) -> tuple[str, str]:
    """:func:`event_words` of the model a result records (``attrs["model_spec"]``); the can's
    if the attributes do not name a usable model."""
    import warnings

    from .model.base import model_from_attrs

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return event_words(model_from_attrs(dict(attrs)))
    except (ValueError, TypeError, KeyError):
        return _DEFAULT
