"""Wording shared by the plain summary and the plots' titles."""

from __future__ import annotations


def counted(n: int, noun: str) -> str:
    """`n` and `noun`, plural unless `n` is 1: '1 pile', '0 piles', '3 piles'."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"
