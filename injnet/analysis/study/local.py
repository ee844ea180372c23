"""The local pool: a study's points on worker processes of this machine, each worker owning
its compiled circuits (made by the pool's initializer)."""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool

from ...core.errors import InjnetError
from ...solver.compiled import CompiledCircuits
from .point import COMPILED_KEPT, Study, measure

#: seconds a stopped sweep gives each terminated worker before it is killed
STOP_WAIT = 5.0
#: a local worker process's study and its compiled circuits, made by the pool's initializer
_WORKER: dict[str, object] = {}


def _start_worker(study: Study) -> None:
    _WORKER.update(study=study, cache=CompiledCircuits(COMPILED_KEPT))


def _measure_in_worker(point: Mapping[str, object]) -> dict[str, object]:
    return measure(_WORKER["study"], point, _WORKER["cache"])  # type: ignore[arg-type]


def local_rows(study: Study, points: Sequence[Mapping[str, object]], todo: Sequence[int],
                jobs: int | None) -> Iterator[tuple[int, dict[str, object]]]:
    """(point index, measured row) as the runs finish on a pool of local processes."""
    pool = ProcessPoolExecutor(max_workers=jobs, initializer=_start_worker, initargs=(study,))
    stopped = False
    try:
        futures = {pool.submit(_measure_in_worker, points[k]): k for k in todo}
        for future in as_completed(futures):
            yield futures[future], future.result()
    except BrokenProcessPool:
        raise InjnetError("a worker process died (out of memory, or a crash in the solver); "
                          "the finished rows are kept") from None
    except (KeyboardInterrupt, GeneratorExit):  # Ctrl-C, SIGTERM, a failed write: the workers
        # end with the study, without waiting on the pool's own shutdown (its queue threads
        # can wait forever on workers that were killed mid-task)
        stopped = True
        processes = list((getattr(pool, "_processes", None) or {}).values())
        for process in processes:
            process.terminate()
        pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.join(timeout=STOP_WAIT)
            if process.is_alive():
                process.kill()
        raise
    finally:
        if not stopped:
            pool.shutdown(wait=True, cancel_futures=True)
