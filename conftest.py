"""Import the packages before collection.

pytest runs with ``--import-mode=importlib`` and collects doctests from the package
folders; a package module collected before the package itself was imported would be
loaded a second time under the same name, with registries of its own. Importing the
packages first makes every collected module the one the code uses.
"""

import boost  # noqa: F401
import dem  # noqa: F401
