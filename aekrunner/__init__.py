"""aekrunner: course strategies for ET Robocon balancing line tracers, checked and dry-run."""

from . import native

__version__ = "0.1.0"

native.install()  # picks the compiled or the plain per-tick modules at their first import
