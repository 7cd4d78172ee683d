"""Proofs for every ring size at once: the rule as a local rule on lifted configurations.

- :mod:`recurrence.allsizes.lifted`: each car carries its displacement; the rule becomes local;
- :mod:`recurrence.allsizes.proof`: the record every proof returns and the sets of ring sizes it speaks of;
- :mod:`recurrence.allsizes.graph`: the de Bruijn graph whose closed walks are the lifted rings;
- :mod:`recurrence.allsizes.lengths`: the lengths of closed walks through marked nodes, exactly;
- :mod:`recurrence.allsizes.image`: whether patterns occur in ``T^k(S)`` for every ring size;
- :mod:`recurrence.allsizes.certificate`: certificates that patterns never occur in a recurrent state, their
  file format and their brute-force check; :mod:`recurrence.allsizes.cycles`: the exact "no positive cycle"
  check; :mod:`recurrence.allsizes.windows`: the graph a certificate is checked on;
  :mod:`recurrence.allsizes.lp`: the linear program that finds one; :mod:`recurrence.allsizes.recurrent`:
  :func:`~recurrence.allsizes.recurrent.prove_recurrent` and the exact check of a certificate.

The modules are imported on use (this package's import loads none of them).
"""

__all__: list[str] = []
