"""Sphinx configuration of the recurrence documentation (built with warnings as errors by the tests)."""

import recurrence

project = "recurrence"
author = "The recurrence developers"
copyright = "2026, The recurrence developers"  # noqa: A001 - the name Sphinx reads
release = version = recurrence.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_nb",
    "sphinxarg.ext",
]
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".ipynb": "myst-nb"}
exclude_patterns = ["_build", "**.ipynb_checkpoints"]
myst_enable_extensions = ["dollarmath"]
nb_execution_mode = "force"  # the notebooks are committed without outputs: run them for the site
nb_execution_timeout = 300
nb_execution_raise_on_error = True
autosummary_generate = True
templates_path = ["_templates"]
autodoc_default_options = {"members": True, "member-order": "bysource"}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
html_theme = "furo"
html_title = f"recurrence {release}"
suppress_warnings = ["mystnb.unknown_mime_type"]


def _skip_type_aliases(app: object, what: str, name: str, obj: object, skip: bool, options: object) -> bool:
    """Type aliases (``tuple[...]`` objects) are documented in their module's docstring, not as members."""
    import types

    return skip or isinstance(obj, types.GenericAlias)


def setup(app: object) -> None:
    app.connect("autodoc-skip-member", _skip_type_aliases)  # type: ignore[attr-defined]
