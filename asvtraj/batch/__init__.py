"""Batches: scenarios x objectives x seeds on worker processes or a Dask cluster, and the
comparison tables (the paper's Table I among them).

The names below are what this stage offers the stages after it, each loaded on first use;
inside the package, code imports them from their modules.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(__name__, submod_attrs={
    "compare": ["Job", "run_batch", "batch_jobs", "paper_jobs", "write_table", "read_table",
        "PAPER_ROWS"],
})
