"""A name → object registry that answers unknown names with "did you mean …"."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Generic, TypeVar

from mhbp.errors import RegistryError, did_you_mean

T = TypeVar("T")


class Registry(Generic[T]):
    """Objects found by name, like Gymnasium's ``registration.py``."""

    def __init__(self, what: str) -> None:
        self.what = what
        self._items: dict[str, T] = {}

    def register(self, name: str, item: T) -> T:
        if name in self._items:
            raise RegistryError(f"{self.what} '{name}' is registered twice")
        self._items[name] = item
        return item

    def get(self, name: str) -> T:
        try:
            return self._items[name]
        except KeyError:
            known = ", ".join(sorted(self._items)) or "none"
            raise RegistryError(
                f"unknown {self.what} '{name}'{did_you_mean(name, self._items.keys())}; known: {known}"
            ) from None

    def names(self) -> list[str]:
        return sorted(self._items)

    def __contains__(self, name: object) -> bool:
        return name in self._items

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())
