"""`cloudbake.cli`: the command line, whose modules live in the repository's top-level cli/.

In a built wheel this file is replaced by cli/__init__.py (pyproject.toml force-includes cli/
as cloudbake/cli/). In a checkout, and so in the editable install, this stub adds cli/ to the
package's path, so `cloudbake.cli.main` is cli/main.py there too. No top-level `cli` package is
installed, so none can clash with another distribution's.
"""

from pathlib import Path

_CHECKOUT_CLI = Path(__file__).resolve().parent.parent.parent / "cli"
if (_CHECKOUT_CLI / "main.py").is_file():
    __path__.append(str(_CHECKOUT_CLI))  # noqa: F821 - the package's own __path__
