"""Let worker processes start from a script read from standard input.

Python gives such a script (``python - <<EOF``, ``cat study.py | python``) the ``__file__``
``"<stdin>"``. The *spawn* start method of :mod:`multiprocessing`, which Dask's
``LocalCluster(processes=True)`` uses for its workers, re-runs ``__main__.__file__`` in every
new process, cannot find ``<stdin>`` and the cluster fails to start ("Nanny failed to start").
Without a ``__file__`` spawn treats ``__main__`` as an interactive session and starts the
workers; so when ``__file__`` is a pseudo-file of that kind, which no process can open, it is
removed. Nothing else changes: tracebacks take file names from code objects, not from
``__main__``.
"""

from __future__ import annotations

import os
import sys


def forget_pseudo_file() -> None:
    main = sys.modules.get("__main__")
    name = getattr(main, "__file__", None)
    if (
        main is not None
        and isinstance(name, str)
        and name.startswith("<")
        and name.endswith(">")
        and not os.path.exists(name)
    ):
        try:
            del main.__file__
        except AttributeError:  # a __main__ that does not allow it: leave it be
            pass
