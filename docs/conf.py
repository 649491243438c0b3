"""Sphinx configuration of granucoh's documentation (``pip install ".[docs]"``, then
``sphinx-build -W -b html docs docs/_build/html``)."""

from importlib.metadata import version as _version

project = "granucoh"
author = "the granucoh developers"
release = _version("granucoh")
version = release

extensions = [
    "myst_nb",                # the pages are MyST Markdown; the notebooks run at each build
    "sphinx.ext.autodoc",     # the API reference from the docstrings
    "sphinx.ext.napoleon",    # numpydoc-style sections in them
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
]
source_suffix = {".md": "myst-nb", ".ipynb": "myst-nb"}
root_doc = "index"
exclude_patterns = ["_build", "figures/*.md"]
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
autodoc_member_order = "bysource"
autodoc_typehints = "description"
napoleon_numpy_docstring = True
napoleon_google_docstring = False
# the example notebook (a link to examples/table3_fig8.ipynb) runs at every build, and a cell
# that raises fails it: the docs cannot show a notebook that no longer works
nb_execution_mode = "force"
nb_execution_raise_on_error = True
nb_execution_timeout = 600
nb_execution_in_temp = True  # its figure file goes to a temporary folder, not into docs/
nb_merge_streams = True

html_theme = "pydata_sphinx_theme"
html_title = "granucoh"
html_theme_options = {
    "navigation_depth": 2,
    "show_toc_level": 2,
    "navbar_align": "left",
    "footer_start": ["copyright"],
}
html_static_path = []
html_sidebars = {"**": []}  # the pages are one level deep: the navbar and the page's own
#                             table of contents navigate them
