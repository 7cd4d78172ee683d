"""Test configuration: Hypothesis without per-example deadlines (timing is never tested)."""

from hypothesis import settings

settings.register_profile("default", deadline=None, max_examples=60)
settings.load_profile("default")
