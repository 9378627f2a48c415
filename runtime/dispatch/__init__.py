"""Where jobs run: a backend maps a job function over jobs and yields each result as it finishes.

``lilo bench`` runs its episodes through one; any command whose jobs are independent and seeded by
themselves (``lilo collect``'s demonstrations) can run through the same backends and flags.
"""

from runtime.dispatch.base import Backend, BackendError, LostFn
from runtime.dispatch.options import BACKENDS, add_backend_arguments, open_backend

__all__ = ["BACKENDS", "Backend", "BackendError", "LostFn", "add_backend_arguments", "open_backend"]
