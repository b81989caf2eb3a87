"""Smoke runs of the hrc-gym command (the full bench is not a test)."""
import json

import pytest

from hrc_gym.cli import build_parser, main
from hrc_gym.errors import UnknownNameError


def test_help_lists_subcommands(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    assert "bench" in out and "render" in out and "demo" in out


def test_bench_smoke_writes_table_files_and_figures(tmp_path, capsys):
    out = tmp_path / "bench"
    assert main(["bench", "--scenarios", "approach", "track", "--filters", "none", "tvzcbf", "--seeds", "1",
                 "--max-steps", "60", "--jobs", "1", "--out", str(out)]) == 0
    episodes = json.loads((out / "episodes.json").read_text())
    assert len(episodes) == 4 and {"peak_contact_force", "cost_rate", "filter_time_p99"} <= set(episodes[0])
    assert (out / "episodes.csv").read_text().count("\n") == 5
    assert (out / "fig3_boundary.png").stat().st_size > 0 and (out / "fig8b_contact_forces.png").exists()
    assert "| Approach | tvzcbf |" in capsys.readouterr().out


def test_render_writes_a_gif(tmp_path):
    out = tmp_path / "ep.gif"
    assert main(["render", "approach", "--filter", "none", "--steps", "12", "--out", str(out)]) == 0
    assert out.read_bytes()[:3] == b"GIF"


def test_bad_names():
    with pytest.raises(UnknownNameError, match="Approach"):
        main(["bench", "--scenarios", "juggle", "--max-steps", "1", "--jobs", "1"])
    with pytest.raises(SystemExit):
        build_parser().parse_args(["bench", "--filters", "magic"])
