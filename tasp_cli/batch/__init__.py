"""``tasp batch``: many problems and seeds, each item in its own process, one table.

Layout: ``spec`` (the document), ``items`` (expansion and content keys), ``process``
(one isolated process), ``runner`` (one item: plan, simulate, its row), ``table``
(JSONL journal and Parquet), ``local`` and ``ray_backend`` (where items run), ``run``
(the coordinator the CLI calls).
"""
