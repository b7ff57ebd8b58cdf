"""Estimated cost of a call, from a small table of list prices (package data ``prices.toml``).

A model is looked up by the longest table key its name starts with (a ``vendor/`` prefix, as
gateways write it, is dropped first): ``claude-sonnet-4-5-20250929`` -> ``claude-sonnet-4``. A model
the table does not know (a local model, a new release) costs 0.0 and is reported as not priced.
"""

from __future__ import annotations

import tomllib
from functools import cache
from importlib import resources
from typing import NamedTuple

from pydantic import BaseModel, ConfigDict, Field

from roboasm.llm.base import Usage

__all__ = ["Price", "PriceMatch", "estimate_cost", "price_of", "prices"]

_PER_TOKEN = 1e-6  # the table is in USD per million tokens


class Price(BaseModel):
    """USD per million tokens of one model."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    input: float = Field(ge=0)
    cached_input: float = Field(ge=0)
    output: float = Field(ge=0)
    cache_write: float | None = Field(default=None, ge=0, description="Cache writes; default: input.")


class PriceMatch(NamedTuple):
    """The table entry for a model: ``priced`` is False (and every price 0) when none matches."""

    key: str
    price: Price
    priced: bool


_FREE = Price(input=0.0, cached_input=0.0, output=0.0)


@cache
def prices() -> dict[str, Price]:
    """The price table, read once from the package."""
    text = resources.files("roboasm.llm").joinpath("prices.toml").read_text(encoding="utf-8")
    return {key: Price.model_validate(entry) for key, entry in tomllib.loads(text)["models"].items()}


def price_of(model: str) -> PriceMatch:
    """The entry whose key is the longest prefix of ``model`` (case-insensitive)."""
    name = model.lower().rpartition("/")[2]
    keys = [key for key in prices() if name.startswith(key)]
    if not keys:
        return PriceMatch("", _FREE, priced=False)
    key = max(keys, key=len)
    return PriceMatch(key, prices()[key], priced=True)


def estimate_cost(model: str, usage: Usage, *, cache_write_tokens: int = 0) -> float:
    """Estimated USD of one call; ``usage.input_tokens`` includes the cached and cache-written tokens."""
    price = price_of(model).price
    written = min(cache_write_tokens, usage.input_tokens)
    cached = min(usage.cached_tokens, usage.input_tokens - written)
    fresh = usage.input_tokens - cached - written
    write_price = price.input if price.cache_write is None else price.cache_write
    total = fresh * price.input + cached * price.cached_input + written * write_price
    return (total + usage.output_tokens * price.output) * _PER_TOKEN
