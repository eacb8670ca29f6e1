"""Small combinators over concurrent.futures.Future, for answers that arrive on I/O threads."""

from __future__ import annotations

import threading
from collections.abc import Callable
from concurrent.futures import Future
from typing import TypeVar

T = TypeVar("T")
U = TypeVar("U")


def failed(error: BaseException) -> Future[T]:
    """A future that has already failed with `error`."""
    future: Future[T] = Future()
    future.set_exception(error)
    return future


def then(future: Future[T], convert: Callable[[T], U]) -> Future[U]:
    """A future of `convert(result)`; fails as `future` fails, or with what `convert` raises."""
    out: Future[U] = Future()

    def done(f: Future[T]) -> None:
        error = f.exception()
        if error is not None:
            out.set_exception(error)
            return
        try:
            out.set_result(convert(f.result()))
        except Exception as exc:
            out.set_exception(exc)

    future.add_done_callback(done)
    return out


def gather(futures: list[Future[T]], combine: Callable[[list[T]], U]) -> Future[U]:
    """One future for several: `combine(results)`, or the first error once all are done."""
    out: Future[U] = Future()
    left = [len(futures)]
    lock = threading.Lock()

    def done(_f: Future[T]) -> None:
        with lock:
            left[0] -= 1
            if left[0]:
                return
        errors = [e for f in futures if (e := f.exception()) is not None]
        if errors:
            out.set_exception(errors[0])
        else:
            out.set_result(combine([f.result() for f in futures]))

    if not futures:
        out.set_result(combine([]))
    for future in futures:
        future.add_done_callback(done)
    return out
