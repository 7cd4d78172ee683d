"""Proofs for every ring size: local descriptions of the rule and what they prove for every ``K`` at once."""

__all__: list[str] = []
