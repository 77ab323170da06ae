"""Batches of sources handed to Python threads (the kernels release the GIL); each source's
sums are written by one thread to its own row, so any number of threads gives the same bits."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np


def _in_batches(function, n_tasks, batch, arguments, workers, shape):
    """Run function(first, last, *arguments, sums) over tasks 0 .. n_tasks - 1 in batches,
    on `workers` threads, and return sums (zeroed first).

    Batches keep an interrupt prompt: a running kernel cannot be stopped, so on Ctrl-C or
    SIGTERM the batches not started are cancelled and the running ones (a fraction of a
    second each) are waited for.
    """
    sums = np.zeros(shape)
    batches = [(first, min(first + batch, n_tasks)) for first in range(0, n_tasks, batch)]
    threads = max(1, min(workers, len(batches)))
    if threads == 1:
        for first, last in batches:
            function(first, last, *arguments, sums)
        return sums
    with ThreadPoolExecutor(threads) as pool:
        # Each batch writes its own rows of sums; .result() re-raises a batch's error.
        futures = [pool.submit(function, first, last, *arguments, sums) for first, last in batches]
        try:
            for future in futures:
                future.result()
        except BaseException:
            for future in futures:
                future.cancel()
            raise
    return sums
