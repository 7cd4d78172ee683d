# Notebooks are committed without outputs: `pre-commit install` once, and every commit strips them.
# Without pre-commit: python notebooks/strip_outputs.py (tests/test_notebooks.py checks it was done).
repos:
  - repo: local
    hooks:
      - id: strip-notebook-outputs
        name: strip notebook outputs
        entry: python notebooks/strip_outputs.py
        language: system
        files: ^notebooks/.*\.ipynb$
