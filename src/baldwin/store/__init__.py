"""Storage: the SQLite experiment store and the file-system guards it stands on.

`database.py` is the store of a run directory (resume, exports), `sqlite.py` opens and seals SQLite
files, `lock.py` owns a directory while a command writes it, `files.py` writes files atomically and
reads them bounded, `limits.py` checks memory and disk budgets before work starts. `baldwin.store`
re-exports the store, so `from baldwin.store import Store` reads as before.
"""

from baldwin.store.database import *  # noqa: F401,F403
