"""The errors of the package: one root, one class per kind of refusal.

Every error the package raises on purpose is a :class:`RecurrenceError`, so ``except RecurrenceError``
catches a refusal and nothing else (a bug stays a traceback).  Each kind keeps the built-in base that
callers may rely on: bad input is a :class:`ValueError` (and a :class:`TypeError` when it is of the
wrong type), work that broke while running is a :class:`RuntimeError`.

====================  =====================================================================
class                 raised when
====================  =====================================================================
``ModelError``        a ring, a state, a pattern or an argument the model does not allow
``ModelTypeError``    an argument of the wrong type (also a ``TypeError``)
``ResourceError``     work refused up front because it would not fit (memory, time, steps,
                      graph size); the message gives the estimate
``StoreError``        a results store that cannot be opened, read or written
``RecordError``       a record (JSON) that is not of the expected shape
``ClaimError``        a claim that cannot be loaded or run
``ClaimFileError``    a claims file's folder that cannot be read
``CertificateError``  a certificate file that cannot be read
``ExecutionError``    a worker process or a Dask cluster that failed while running
====================  =====================================================================

>>> issubclass(MemoryLimitError, ResourceError), issubclass(StoreError, ValueError)
(True, True)
"""

from __future__ import annotations

__all__ = [
    "CertificateError",
    "ClaimError",
    "ClaimFileError",
    "ExecutionError",
    "MemoryLimitError",
    "ModelError",
    "ModelTypeError",
    "RecordError",
    "RecurrenceError",
    "ResourceError",
    "StepLimitError",
    "StoreError",
    "TimeLimitError",
]


class RecurrenceError(Exception):
    """The root of every error the package raises on purpose; the message names the problem."""


class ModelError(RecurrenceError, ValueError):
    """A ring, a state or an argument that the model does not allow; the message names the problem."""


class ModelTypeError(ModelError, TypeError):
    """An argument of the wrong type: a :class:`TypeError` that is also a :class:`ModelError`."""


class ResourceError(RecurrenceError, ValueError):
    """Work refused up front because it would not fit; the message gives the estimate."""


class MemoryLimitError(ResourceError):
    """A run whose memory estimate exceeds the limit; refused before allocating anything."""


class TimeLimitError(ResourceError):
    """A run estimated to take longer than the time limit; refused before it starts."""


class StepLimitError(ResourceError):
    """An orbit not closed within the step limit, or one that cannot close within it.

    Attributes
    ----------
    steps : int
        Applications of ``T`` done before stopping (``0`` when refused up front).
    at_least : int
        A proven lower bound on ``μ + λ`` (the transient plus the period).
    """

    def __init__(self, message: str, steps: int, at_least: int) -> None:
        super().__init__(message)
        self.steps, self.at_least = steps, at_least


class StoreError(RecurrenceError, ValueError):
    """A results store that cannot be opened, read or written; the message says which and why."""


class RecordError(RecurrenceError, ValueError):
    """A record whose JSON is not of the expected shape; the message names the field."""


class ClaimError(RecurrenceError, ValueError):
    """A claim that cannot be loaded or run: a broken claims file, or a check that raised."""


class ClaimFileError(ClaimError):
    """A claims file's folder that cannot be read, or holds too much to read up front."""


class CertificateError(RecurrenceError, ValueError):
    """A certificate that cannot be read: the message names the first problem."""


class ExecutionError(RecurrenceError, RuntimeError):
    """A worker process or a Dask cluster that failed while the work ran."""
