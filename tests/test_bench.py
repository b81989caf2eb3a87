"""hrc_gym.bench.run_bench's dispatch: longest episodes first, results in the sweep's order."""
from __future__ import annotations

from hrc_gym import bench, parallel


def test_longest_episodes_are_dispatched_first_and_results_keep_the_sweep_order(monkeypatch):
    seen = {}

    def fake_run_jobs(fn, jobs, **kw):
        seen["jobs"], seen["kw"] = list(jobs), kw
        return [("result", j) for j in jobs]

    monkeypatch.setattr(parallel, "run_jobs", fake_run_jobs)
    out = bench.run_bench(["track", "pickplace", "handguide"], ["none", "tvzcbf"], [0], jobs=2, progress=False)
    sweep = [(bench.resolve_scenario(s), f, 0, None, False) for s in ("track", "pickplace", "handguide")
             for f in ("none", "tvzcbf")]
    assert out == [("result", t) for t in sweep]  # the sweep's order
    assert [j[0] for j in seen["jobs"]] == ["hrc_gym/PickPlace-v0"] * 2 + ["hrc_gym/HandGuide-v0"] * 2 + ["hrc_gym/Track-v0"] * 2
    assert seen["kw"]["backend"] == "process" and seen["kw"]["workers"] == 2
    bench.run_bench(["track"], ["none"], [0], jobs=1, progress=False)
    assert seen["kw"]["backend"] == "serial"
