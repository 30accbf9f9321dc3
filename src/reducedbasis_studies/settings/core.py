"""The settings machinery: the :class:`Settings` mixin, the method and reading names, shared checks."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import MISSING, fields
from typing import Any

__all__ = ["BASIS_METHOD_NAMES", "PAPER_METHODS", "READINGS", "PAPER_READING", "Settings", "reading_setting",
           "method_readings", "check_relative_targets"]


#: Every basis method of the comparison, in the order of the data files.
BASIS_METHOD_NAMES = ("path_derivatives", "snapshots", "ritz", "modal", "guyan", "pod")
#: The two methods the paper's figures compare: Noor's path derivatives and the suggested snapshots.
PAPER_METHODS = ("path_derivatives", "snapshots")
#: (start, source) of the four window-start readings (``docs/methods.md``, "Readings"); the first
#: is the one a user can run, and the reading of every method outside :data:`PAPER_METHODS`.
READINGS = (("reduced", "restart"), ("reduced", "reference"), ("unreduced", "reference"),
            ("unreduced", "restart"))
#: The value of a ``reading`` setting that means "the reading the readings study selects".
PAPER_READING = "paper"


def reading_setting(value: Any, key: str = "reading") -> str | tuple[str, str]:
    """A ``reading`` setting: :data:`PAPER_READING`, or one ``(start, source)`` of :data:`READINGS`.

    Raises
    ------
    ValueError
        Naming ``key`` and ``value`` when it is neither.

    Examples
    --------
    >>> reading_setting(["reduced", "restart"])
    ('reduced', 'restart')
    >>> reading_setting("paper")
    'paper'
    """
    if isinstance(value, str):
        if value == PAPER_READING:
            return value
    elif hasattr(value, "__iter__") and not isinstance(value, (bytes, Mapping)):
        pair = tuple(value)
        if pair in READINGS:
            return pair  # type: ignore[return-value]
    starts = sorted({start for start, _ in READINGS})
    sources = sorted({source for _, source in READINGS})
    raise ValueError(f"{key} = {value!r}: must be {PAPER_READING!r} or [start, source] with start one of "
                     f"{starts} and source one of {sources}")


def method_readings(method: str) -> tuple[tuple[str, str], ...]:
    """The readings a study's data file holds for ``method``: all four for the paper's two, else the first.

    Examples
    --------
    >>> method_readings("modal")
    (('reduced', 'restart'),)
    """
    return READINGS if method in PAPER_METHODS else READINGS[:1]


def _coerce(value: Any, default: Any, key: str) -> Any:
    """``value`` in the shape of ``default``: tuples for lists, settings for mappings."""
    if isinstance(default, Settings):
        return type(default).from_config(value, key)
    if isinstance(default, tuple):
        if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
            raise ValueError(f"{key} = {value!r}: must be a list")
        items = tuple(value)
        if default and isinstance(default[0], float):
            items = tuple(float(item) for item in items)
        return items
    if isinstance(default, dict):
        if not isinstance(value, Mapping):
            raise ValueError(f"{key} = {value!r}: must be a mapping")
        return dict(value)
    if isinstance(default, bool) or isinstance(default, str):
        return value
    if isinstance(default, float) and not isinstance(value, bool):
        return float(value)
    return value


class Settings:
    """Mixin of the settings dataclasses: construction from a config section."""

    @classmethod
    def from_config(cls, section: Mapping[str, Any] | None = None, name: str | None = None):
        """The settings of a config ``section``; keys it leaves out keep their defaults.

        Parameters
        ----------
        section : mapping, optional
            The section as read from the config (lists become tuples, nested
            sections nested settings). ``None`` or ``{}``: all defaults.
        name : str, optional
            The section's name in error messages (the class's by default).

        Raises
        ------
        ValueError
            For a key the section may not hold, named with its value.

        Examples
        --------
        >>> from reducedbasis_studies.settings import SpringMassSettings
        >>> SpringMassSettings.from_config({"m": [2, 3], "T": 0.2}).m
        (2, 3)
        """
        name = name or cls.__name__
        section = {} if section is None else section
        if not isinstance(section, Mapping):
            raise ValueError(f"{name} = {section!r}: must be a mapping")
        # The fields' defaults, without constructing a default instance (a class may have required settings).
        defaults = {f.name: f.default if f.default is not MISSING else f.default_factory() for f in fields(cls)}
        unknown = sorted(set(section) - set(defaults))
        if unknown:
            raise ValueError(f"{name}: unknown key(s) {unknown}; known: {sorted(defaults)}")
        values = {key: _coerce(value, defaults[key], f"{name}.{key}") for key, value in section.items()}
        return cls(**values)

    def to_config(self) -> dict[str, Any]:
        """The settings as a config section (tuples as lists), e.g. for a rule's parameters."""
        section = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, Settings):
                value = value.to_config()
            elif isinstance(value, tuple):
                value = list(value)
            section[f.name] = value
        return section


def check_relative_targets(values, key: str) -> None:
    """``ValueError`` naming ``key`` unless every requested error lies in (0, 1) (relative to the peak)."""
    for value in values:
        if not (isinstance(value, (int, float)) and 0 < value < 1):
            raise ValueError(f"{key}: {value!r} must lie in (0, 1) (relative to the peak)")
