"""Reading a campaign's TOML tables: typed values, with the file and key path in every error."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, TypeGuard, TypeVar, overload

from ..errors import ConfigError

_REQUIRED: Any = object()
_Choice = TypeVar("_Choice", bound=str)


def is_number(value: object) -> TypeGuard[float]:
    """An int or float that is not a bool (TOML's true is not a number)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


class Table:
    """One TOML table of a campaign file; ``key`` is its dotted path there (``""`` at the top)."""

    def __init__(self, data: object, *, path: str, key: str = "") -> None:
        if not isinstance(data, Mapping):
            raise ConfigError(path, key, f"expected a table, got {data!r}")
        self.data, self.path, self.key = data, path, key

    def where(self, key: str) -> str:
        return f"{self.key}.{key}" if self.key else key

    def error(self, key: str | None, message: str) -> ConfigError:
        return ConfigError(self.path, self.key if key is None else self.where(key), message)

    def check_keys(self, valid: Iterable[str]) -> None:
        """Refuse keys other than ``valid``, listing the valid ones."""
        valid = tuple(valid)
        for key in self.data:
            if key not in valid:
                raise self.error(key, f"unknown key {key!r}; valid keys: {', '.join(valid)}")

    def __contains__(self, key: str) -> bool:
        return key in self.data

    def value(self, key: str, default: Any = _REQUIRED) -> Any:
        if key in self.data:
            return self.data[key]
        if default is _REQUIRED:
            raise self.error(None, f"missing key {key!r}")
        return default

    def number(
        self, key: str, *, default: Any = _REQUIRED, minimum: float | None = None, above: float | None = None
    ) -> float:
        """A finite number, >= ``minimum`` or > ``above`` when given."""
        value = self.value(key, default)
        if not is_number(value) or not math.isfinite(value):
            raise self.error(key, f"expected a finite number, got {value!r}")
        if minimum is not None and value < minimum:
            raise self.error(key, f"must be >= {minimum:g}, got {value!r}")
        if above is not None and value <= above:
            raise self.error(key, f"must be > {above:g}, got {value!r}")
        return float(value)

    def integer(self, key: str, *, default: Any = _REQUIRED, minimum: int | None = None) -> int:
        value = self.value(key, default)
        if not isinstance(value, int) or isinstance(value, bool):
            raise self.error(key, f"expected a whole number, got {value!r}")
        if minimum is not None and value < minimum:
            raise self.error(key, f"must be >= {minimum}, got {value!r}")
        return value

    @overload
    def text(self, key: str, *, default: str = ...) -> str: ...
    @overload
    def text(self, key: str, *, default: _Choice = ..., choices: Sequence[_Choice]) -> _Choice: ...
    @overload
    def text(self, key: str, *, default: None, choices: Sequence[_Choice]) -> _Choice | None: ...
    def text(self, key: str, *, default: Any = _REQUIRED, choices: Sequence[str] | None = None) -> str | None:
        """A non-empty string, one of ``choices`` when given (typed as they are); None only as the
        ``default`` of an absent key."""
        value = self.value(key, default)
        if value is None:
            return value
        if not isinstance(value, str) or not value:
            raise self.error(key, f"expected a non-empty string, got {value!r}")
        if choices is not None and value not in choices:
            raise self.error(key, f"unknown value {value!r}; valid: {', '.join(choices)}")
        return value

    def numbers(self, key: str, size: int, *, default: Any = _REQUIRED) -> tuple[float, ...]:
        """A list of ``size`` finite numbers."""
        value = self.value(key, default)
        if (
            not isinstance(value, (list, tuple))
            or len(value) != size
            or not all(is_number(v) and math.isfinite(v) for v in value)
        ):
            raise self.error(key, f"expected a list of {size} numbers, got {value!r}")
        return tuple(float(v) for v in value)

    def table(self, key: str) -> Table | None:
        """The sub-table ``key`` (None when absent)."""
        return Table(self.data[key], path=self.path, key=self.where(key)) if key in self.data else None

    def tables(self, key: str) -> list[Table]:
        """The array of tables ``key`` (``[[key]]``; empty when absent)."""
        value = self.data.get(key, [])
        if not isinstance(value, list):
            raise self.error(key, f"expected an array of tables ([[{key}]]), got {value!r}")
        return [Table(v, path=self.path, key=f"{self.where(key)}[{i}]") for i, v in enumerate(value)]
