"""hrc_gym.parallel: the serial, process and Ray backends give the same episodes, in order."""
from __future__ import annotations

import math
import operator
import sys

import pytest

from hrc_gym import bench
from hrc_gym.errors import UnknownNameError
from hrc_gym.metrics import METRIC_FIELDS
from hrc_gym.parallel import BACKENDS, JobRunner, run_jobs

# A small sweep: 2 scenarios x 2 filters x 2 seeds, 40 control steps each. Track's hand is
# near the arm from the start and Approach's sweep is fast, so the filters act in 40 steps.
SWEEP = dict(scenarios=["track", "approach"], filters=["tvzcbf", "ssm"], seeds=[0, 1], max_steps=40, progress=False)
TIMING = ("filter_time_p50", "filter_time_p99")  # wall-clock, the only fields allowed to differ


def _metrics(results):
    rows = []
    for rec, m in results:
        meta = rec["meta"]
        rows.append(((meta["scenario"], meta["filter"], meta["seed"]), {k: m[k] for k in METRIC_FIELDS if k not in TIMING}))
    return rows


def _assert_identical(a, b):
    assert [k for k, _ in a] == [k for k, _ in b]  # same episodes in the same order
    for (key, ma), (_, mb) in zip(a, b):
        for f in ma:
            va, vb = ma[f], mb[f]
            same = (va == vb) or (isinstance(va, float) and math.isnan(va) and math.isnan(vb))
            assert same, f"{key} {f}: {va!r} != {vb!r}"


@pytest.fixture(scope="module")
def serial():
    return _metrics(bench.run_bench(jobs=1, backend="serial", **SWEEP))


def test_sweep_is_not_trivial(serial):
    assert len(serial) == 8
    assert all(m["steps"] == 40 for _, m in serial)
    # the filters had something to do: the barriers differ between episodes
    assert len({round(m["min_h"], 9) for (_, f, _), m in serial if f == "tvzcbf"}) > 1


def test_process_pool_gives_identical_metrics(serial):
    _assert_identical(serial, _metrics(bench.run_bench(jobs=2, backend="process", **SWEEP)))


def test_local_ray_gives_identical_metrics(serial):
    pytest.importorskip("ray")
    _assert_identical(serial, _metrics(bench.run_bench(jobs=2, backend="ray", **SWEEP)))


@pytest.mark.parametrize("backend", ["serial", "process"])
def test_order_and_errors(backend):
    jobs = list(range(7))
    assert run_jobs(operator.neg, jobs, backend=backend, workers=2) == [-j for j in jobs]
    assert run_jobs(operator.neg, [], backend=backend) == []
    with pytest.raises(ValueError, match="math domain error"):
        run_jobs(math.sqrt, [4.0, -1.0], backend=backend, workers=2)


def test_runner_is_reused_across_maps():
    with JobRunner("process", workers=2) as pool:
        assert pool.map(operator.neg, [1, 2, 3]) == [-1, -2, -3]
        first = pool._pool
        assert pool.map(abs, [-4, 5]) == [4, 5]
        assert pool._pool is first
    assert pool._pool is None


def test_bad_arguments_name_the_valid_choices():
    with pytest.raises(UnknownNameError, match="backend 'dask'; valid choices: process, ray, serial"):
        run_jobs(abs, [1], backend="dask")
    assert set(BACKENDS) == {"serial", "process", "ray"}
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="workers must be an int >= 1"):
            run_jobs(abs, [1], backend="process", workers=bad)
    with pytest.raises(ValueError, match="address is only for backend='ray'"):
        run_jobs(abs, [1], backend="process", address="auto")


def test_unreachable_ray_address_fails_fast():
    pytest.importorskip("ray")
    import socket

    with socket.socket() as sock:  # a port nobody listens at: bound, never listening
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
        for address in (f"127.0.0.1:{port}", f"ray://127.0.0.1:{port}"):
            with pytest.raises(ConnectionError, match=f"no Ray cluster at address='{address}'"):
                run_jobs(abs, [1], backend="ray", address=address)


def test_missing_ray_says_how_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray -> ImportError
    with pytest.raises(ImportError, match=r'pip install "hrc_gym\[ray\]"'):
        run_jobs(abs, [1], backend="ray")


def test_cli_backend_arguments(monkeypatch, capsys, tmp_path):
    from hrc_gym.cli import build_parser, main

    args = build_parser().parse_args(["bench", "--backend", "ray", "--address", "auto", "--jobs", "2"])
    assert (args.backend, args.address, args.jobs) == ("ray", "auto", 2)
    args = build_parser().parse_args(["evaluate", "--backend", "process", "--jobs", "2"])
    assert (args.backend, args.address, args.jobs) == ("process", None, 2)
    with pytest.raises(SystemExit) as exc:
        main(["bench", "--backend", "dask"])
    assert exc.value.code == 2
    assert "invalid choice: 'dask'" in capsys.readouterr().err
    seen = {}
    monkeypatch.setattr(bench, "run_bench", lambda *a, **kw: seen.update(kw) or [])
    monkeypatch.setattr(bench, "write_outputs", lambda results, out: {"json": out, "csv": out, "summary": out})
    main(["bench", "--address", "ray://head:10001", "--no-figures", "--out", str(tmp_path)])
    assert (seen["backend"], seen["address"]) == ("ray", "ray://head:10001")  # --address implies ray


def test_ray_workers_know_the_ids_for_a_script_function():
    """A function from a script (``__main__``, pickled by value) that makes an hrc_gym id: Ray's
    workers import only what the function names, so ``run_jobs`` imports hrc_gym there first
    (the process backend's forkserver preloads it)."""
    pytest.importorskip("ray")
    ns = {"__name__": "__main__"}
    exec("def first_obs(seed):\n    import gymnasium as gym\n    o, _ = gym.make('hrc_gym/Track-v0').reset(seed=seed)\n"
         "    return float(o.sum())\n", ns)
    fn = ns["first_obs"]
    assert run_jobs(fn, [0, 1], backend="ray", workers=2) == [fn(0), fn(1)]
