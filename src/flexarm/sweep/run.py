"""Running a sweep: chunks of points on local worker processes or a Dask cluster,
resumable from the chunks already finished.

The grid is cut into chunks of consecutive points (:func:`default_chunk_size`); a
chunk is evaluated by :func:`flexarm.sweep.outputs.evaluate_chunk` wherever it runs,
and at most one chunk per worker is in flight, so that memory holds a chunk per
worker and the (small) result arrays, never the grid's arms.

With ``out`` given, each finished chunk is saved at once in the sidecar directory
``OUT.partial/`` (``spec.json``: the spec's fingerprint and the chunk size; one
``chunk_NNNNNN.npz`` per chunk). A sweep that stops — Ctrl-C, a failure — keeps
them; run again with the same ``out`` it evaluates only the missing chunks (a
different spec is refused), and once complete it writes ``out`` and removes the
directory. The results do not depend on where or in which order chunks ran.
"""

from __future__ import annotations

import json
import math
import os
import shutil
from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from flexarm._optional import optional_import
from flexarm._typing import FloatArray
from flexarm.description import ArmDescription
from flexarm.exceptions import ParameterError
from flexarm.io.netcdf import write_netcdf
from flexarm.simulation.progress import ProgressBar
from flexarm.sweep.dataset import build_dataset, write_csv
from flexarm.sweep.outputs import evaluate_chunk, needs
from flexarm.sweep.spec import SweepSpec

__all__ = [
    "default_chunk_size",
    "partial_dir",
    "run_sweep",
]

#: Called in the main process after each chunk is kept (tests interrupt with it).
_after_chunk: Callable[[int], None] | None = None


def default_chunk_size(spec: SweepSpec) -> int:
    """Points per chunk: about 1/32 of the grid, at most 64 modal points or 4
    simulated ones (so a chunk takes about a second), at least 1."""
    cap = 4 if needs(spec.outputs, "simulation") else 64
    return max(1, min(cap, math.ceil(len(spec) / 32)))


def partial_dir(out: str | Path) -> Path:
    """The sidecar directory of finished chunks of the sweep written to ``out``."""
    out = Path(out)
    return out.with_name(out.name + ".partial")


def _cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


class _Store:
    """The finished chunks of a sweep, in memory and (with ``out``) on disk."""

    def __init__(self, spec: SweepSpec, chunk: int, out: Path | None) -> None:
        self.spec = spec
        self.chunk = chunk
        self.n_chunks = math.ceil(len(spec) / chunk)
        sizes = spec.sizes
        self.arrays = {
            name: np.full((len(spec), *(sizes[d] for d in dims)), math.nan)
            for name, (dims, _, _) in spec.variables.items()
        }
        self.done: set[int] = set()
        self.dir = None if out is None else partial_dir(out)
        if self.dir is not None:
            self._open(self.dir)

    def bounds(self, k: int) -> tuple[int, int]:
        return k * self.chunk, min(len(self.spec), (k + 1) * self.chunk)

    def _open(self, where: Path) -> None:
        meta = where / "spec.json"
        fp = self.spec.fingerprint()
        if where.is_dir() and meta.is_file():
            saved = json.loads(meta.read_text(encoding="utf-8"))
            if saved.get("fingerprint") != fp:
                raise _different(where)
            self.chunk = int(saved["chunk_size"])
            self.n_chunks = math.ceil(len(self.spec) / self.chunk)
            for path in sorted(where.glob("chunk_*.npz")):
                k = int(path.stem.split("_")[1])
                with np.load(path) as got:
                    start, stop = self.bounds(k)
                    for name in self.arrays:
                        self.arrays[name][start:stop] = got[name]
                self.done.add(k)
            return
        where.mkdir(parents=True, exist_ok=True)
        doc = {
            "fingerprint": fp,
            "chunk_size": self.chunk,
            "n_points": len(self.spec),
            "dims": list(self.spec.dims),
            "shape": list(self.spec.shape),
            "outputs": list(self.spec.outputs),
        }
        meta.write_text(json.dumps(doc, indent=1), encoding="utf-8")

    def keep(self, k: int, result: Mapping[str, FloatArray]) -> None:
        start, stop = self.bounds(k)
        for name in self.arrays:
            self.arrays[name][start:stop] = result[name]
        if self.dir is not None:
            tmp = self.dir / f"tmp_chunk_{k:06d}.npz"
            np.savez(tmp, **{name: result[name] for name in self.arrays})  # type: ignore[arg-type]
            os.replace(tmp, self.dir / f"chunk_{k:06d}.npz")
        self.done.add(k)

    def points_done(self) -> int:
        return sum(self.bounds(k)[1] - self.bounds(k)[0] for k in self.done)


def _local(
    spec: SweepSpec, store: _Store, todo: list[int], workers: int
) -> Iterator[tuple[int, dict[str, FloatArray]]]:
    """Chunks evaluated here (one worker) or on ``workers`` local processes."""
    if workers == 1:
        for k in todo:
            yield k, evaluate_chunk(spec, *store.bounds(k))
        return
    from concurrent.futures import FIRST_COMPLETED, wait

    pool = _pool(workers)
    queue = list(reversed(todo))
    running: dict[Any, int] = {}
    ok = False
    try:
        while queue or running:
            while queue and len(running) < workers:
                k = queue.pop()
                running[pool.submit(evaluate_chunk, spec, *store.bounds(k))] = k
            finished, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in finished:
                k = running.pop(fut)
                yield k, fut.result()
        ok = True
    finally:
        if not ok:  # interrupted or failed: the workers go, a later sweep starts anew
            _POOLS.pop(workers, None)
            pool.shutdown(wait=True, cancel_futures=True)


#: Worker pools by size, kept for later sweeps of this process (their workers have
#: imported flexarm and loaded its compiled kernels already); shut down at exit.
_POOLS: dict[int, Any] = {}


def _pool(workers: int) -> Any:
    import atexit
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    if workers not in _POOLS:
        if not _POOLS:
            atexit.register(
                lambda: [p.shutdown(cancel_futures=True) for p in _POOLS.values()]
            )
        ctx = multiprocessing.get_context("spawn")  # numba and threads: no fork
        _POOLS[workers] = ProcessPoolExecutor(max_workers=workers, mp_context=ctx)
    return _POOLS[workers]


def _dask(
    spec: SweepSpec, store: _Store, todo: list[int], client: Any
) -> Iterator[tuple[int, dict[str, FloatArray]]]:
    """Chunks evaluated on a Dask cluster, one in flight per worker thread."""
    distributed = optional_import("distributed", "dask")
    info = client.scheduler_info()
    slots = max(1, sum(int(w.get("nthreads", 1)) for w in info["workers"].values()))
    remote_spec = client.scatter(spec, broadcast=True)
    queue = list(reversed(todo))
    running: dict[Any, int] = {}
    pending = distributed.as_completed()
    try:
        while queue or running:
            while queue and len(running) < slots:
                k = queue.pop()
                fut = client.submit(
                    evaluate_chunk, remote_spec, *store.bounds(k), pure=False
                )
                running[fut] = k
                pending.add(fut)
            fut = next(pending)
            k = running.pop(fut)
            yield k, fut.result()
    finally:
        for fut in running:
            fut.cancel()


def connect(address: str) -> Any:
    """A ``dask.distributed.Client`` of the scheduler at ``address``.

    Raises
    ------
    ParameterError
        The scheduler cannot be reached (within 5 s).
    """
    distributed = optional_import("distributed", "dask")
    try:
        return distributed.Client(address, timeout=5)
    except (OSError, TimeoutError, ValueError) as err:
        raise ParameterError(
            f"cannot reach the Dask scheduler at {address!r}: "
            f"{' '.join(str(err).split()) or type(err).__name__}"
        ) from None


def run_sweep(
    arm: ArmDescription | SweepSpec,
    params: Mapping[str, object] | None = None,
    outputs: Sequence[str] | str = ("link_frequencies",),
    *,
    zip: bool = False,
    workers: int | None = None,
    client: Any = None,
    scheduler: str | None = None,
    out: str | Path | None = None,
    csv: str | Path | None = None,
    chunk_size: int | None = None,
    progress: bool | TextIO = False,
) -> Any:
    """Run a sweep and return its xarray Dataset (:mod:`flexarm.sweep.dataset`).

    Parameters
    ----------
    arm : ArmDescription or SweepSpec
        The base arm (then ``params``, ``outputs`` and ``zip`` make the spec), or a
        spec from :meth:`SweepSpec.build`.
    params : mapping
        Parameter -> values: ``"log:1:1e5:50"``, ``"lin:0:0.5:11"``,
        ``"list:2,4,6"``, a sequence (an axis) or one value (fixed)
        (:mod:`flexarm.sweep.spec`).
    outputs : sequence of str or str
        :data:`flexarm.sweep.outputs.OUTPUTS` names (or ``release``, ``move``).
    zip : bool
        Zip the swept parameters (one dimension ``point``) instead of the product.
    workers : int, optional
        Local worker processes; default every core; 1 runs in this process.
    client : dask.distributed.Client, optional
        Run the chunks on this Dask cluster instead.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://HOST:PORT``) to connect to.
    out : str or Path, optional
        NetCDF file to write; also makes the sweep resumable (``OUT.partial/``).
    csv : str or Path, optional
        Long-form CSV to write.
    chunk_size : int, optional
        Points per chunk (default :func:`default_chunk_size`; a resumed sweep keeps
        the chunks it started with).
    progress : bool or file
        Draw a progress bar on stderr (or this stream) when it is a terminal.

    Returns
    -------
    xarray.Dataset

    Raises
    ------
    ParameterError
        Bad parameters or outputs, a ``out.partial`` of another spec, an
        unreachable scheduler, both ``client``/``scheduler`` and ``workers``.
    ModuleNotFoundError
        xarray (extra ``sweep``) or dask (extra ``dask``) not installed.
    """
    optional_import("xarray", "sweep")
    if isinstance(arm, SweepSpec):
        spec = arm
    else:
        if params is None:
            raise ParameterError("`params` must map parameter names to values")
        spec = SweepSpec.build(arm, params, outputs, zip=zip)
    if client is not None and scheduler is not None:
        raise ParameterError("give `client` or `scheduler`, not both")
    if workers is not None:
        if client is not None or scheduler is not None:
            raise ParameterError("`workers` is for local runs: not with a Dask cluster")
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ParameterError(f"`workers` must be an integer >= 1; got {workers!r}")
    if chunk_size is not None and (
        isinstance(chunk_size, bool)
        or not isinstance(chunk_size, int)
        or chunk_size < 1
    ):
        raise ParameterError(
            f"`chunk_size` must be an integer >= 1; got {chunk_size!r}"
        )
    for name, target in (("out", out), ("csv", csv)):
        if target is not None and not Path(target).resolve().parent.is_dir():
            raise ParameterError(
                f"`{name}` must be in an existing directory; "
                f"{Path(target).parent} does not exist"
            )
    own_client = False
    if scheduler is not None:
        client = connect(scheduler)
        own_client = True
    try:
        store = _Store(
            spec,
            chunk_size or default_chunk_size(spec),
            None if out is None else Path(out),
        )
        todo = [k for k in range(store.n_chunks) if k not in store.done]
        stream = progress if not isinstance(progress, bool) else None
        bar = (
            ProgressBar(0, len(spec), stream=stream, label="sweep", counter="point")
            if progress
            else None
        )
        if bar is not None:
            bar(store.points_done())
        if client is not None:
            chunks = _dask(spec, store, todo, client)
        else:
            n = workers or _cpu_count()
            chunks = _local(spec, store, todo, min(n, max(1, len(todo))))
        try:
            for k, result in chunks:
                store.keep(k, result)
                if bar is not None:
                    bar(store.points_done())
                if _after_chunk is not None:
                    _after_chunk(k)
        finally:
            close = getattr(chunks, "close", None)
            if close is not None:
                close()
            if bar is not None:
                bar.close()
    finally:
        if own_client:
            client.close()
    ds = build_dataset(spec, store.arrays)
    if out is not None:
        write_netcdf(ds, out)
    if csv is not None:
        write_csv(ds, csv)
    if store.dir is not None:
        shutil.rmtree(store.dir, ignore_errors=True)
    return ds


def _different(where: Path) -> ParameterError:
    return ParameterError(
        f"{where} holds the finished points of a different sweep; run the same "
        "command to resume it, or remove the directory"
    )


def points_kept(
    out: str | Path, spec: SweepSpec | None = None
) -> tuple[int, int] | None:
    """``(finished points, all points)`` kept in ``out``'s sidecar, or None.

    Raises
    ------
    ParameterError
        With ``spec`` given: the sidecar is of another spec.
    """
    d = partial_dir(out)
    meta = d / "spec.json"
    if not meta.is_file():
        return None
    saved = json.loads(meta.read_text(encoding="utf-8"))
    if spec is not None and saved.get("fingerprint") != spec.fingerprint():
        raise _different(d)
    chunk, n = int(saved["chunk_size"]), int(saved["n_points"])
    done = 0
    for path in d.glob("chunk_*.npz"):
        k = int(path.stem.split("_")[1])
        done += min(n, (k + 1) * chunk) - k * chunk
    return done, n
