"""Running batches on a Dask cluster (the optional ``dask`` extra).

:func:`connect` gives the client (a given ``distributed.Client``, or one connected to a
scheduler address); :func:`run_dask` submits every batch with ``pure=False`` and
collects them with ``as_completed``. A batch whose task fails (a killed worker, a lost
result) is retried as single runs; a single run that fails again is recorded as an
error.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from fcc_pin.errors import ConfigError
from fcc_pin.runs.local import BatchSink, Task
from fcc_pin.runs.outcome import error_message

__all__ = ["check_scheduler", "connect", "dask_threads", "run_dask"]


_SCHEDULER = re.compile(r"^(tcp|tls)://(\[[0-9a-fA-F:.]+\]|[A-Za-z0-9_.-]+):(\d{1,5})$")


def check_scheduler(address: str) -> str:
    """Check a Dask scheduler address of the form ``tcp://host:port``.

    Raises:
        ConfigError: When it is not one.
    """
    match = _SCHEDULER.match(address)
    if match is None or not 0 < int(match.group(3)) < 65536:
        raise ConfigError(
            f"--scheduler {address!r}: expected a Dask scheduler address tcp://host:port, "
            "e.g. tcp://127.0.0.1:8786"
        )
    return address


@contextmanager
def connect(client: Any = None, scheduler: str | None = None) -> Iterator[Any]:
    """The Dask client to run on: ``client`` itself, a new one for ``scheduler``, or None.

    A client made here is closed on exit; a given one is left open.

    Raises:
        ConfigError: When both are given, for a bad address, without Dask installed, or
            when no scheduler answers at the address within 10 s.
    """
    if client is not None and scheduler is not None:
        raise ConfigError("--scheduler: give a Dask client or a scheduler address, not both")
    if client is not None or scheduler is None:
        yield client
        return
    check_scheduler(scheduler)
    try:
        from distributed import Client
    except ImportError:
        raise ConfigError(
            f"--scheduler {scheduler!r}: needs Dask; install the extra: pip install 'fcc-pin[dask]'"
        ) from None
    try:
        own = Client(scheduler, timeout="10s", set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise ConfigError(
            f"--scheduler {scheduler!r}: cannot connect to a Dask scheduler there "
            f"({' '.join(str(exc).split())[:200]})"
        ) from None
    try:
        yield own
    finally:
        own.close()


def dask_threads(client: Any) -> int:
    """Worker threads of the cluster (at least 1, for sizing batches)."""
    workers = client.scheduler_info().get("workers", {})
    return max(1, sum(int(w.get("nthreads", 1)) for w in workers.values()))


def run_dask(
    client: Any,
    items: Sequence[Any],
    batches: list[list[int]],
    sink: BatchSink,
    task: Task,
    extra: tuple[Any, ...] = (),
) -> None:
    """Run ``task([items[i] for i in batch], *extra)`` per batch on a Dask cluster.

    A failed batch is retried as single runs; a single run that fails again is recorded
    as a failure with its message.
    """
    from distributed import as_completed

    futures: dict[Any, tuple[list[int], bool]] = {}
    for batch in batches:
        future = client.submit(task, [items[i] for i in batch], *extra, pure=False)
        futures[future] = (batch, False)
    pending = as_completed(list(futures), loop=client.loop)
    try:
        for future in pending:
            batch, single = futures.pop(future)
            try:
                outcomes = future.result()
            except Exception as exc:  # noqa: BLE001 - a killed worker or a lost result
                if single:
                    sink.fail(batch, f"worker failed: {error_message(exc)}")
                else:
                    for i in batch:
                        retry = client.submit(task, [items[i]], *extra, pure=False)
                        futures[retry] = ([i], True)
                        pending.add(retry)
                continue
            finally:
                future.release()
            sink.finish(batch, outcomes)
    finally:
        for future in futures:
            future.cancel()
