# Notebooks are committed without outputs: `pre-commit install` once, and every commit strips them with
# nbstripout (from the dev extra). Without pre-commit: nbstripout notebooks/*.ipynb
# (tests/test_notebooks.py checks it was done, with nbstripout --verify).
repos:
  - repo: local
    hooks:
      - id: nbstripout
        name: strip notebook outputs (nbstripout)
        entry: nbstripout
        language: system
        files: ^notebooks/.*\.ipynb$
