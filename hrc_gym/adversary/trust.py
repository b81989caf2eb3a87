"""Trusted policy files: SB3 zips unpickle Python objects.

**Loading a stable-baselines3 ``.zip`` runs code from the file**: SB3 stores parts of the
model (the policy class, schedules, spaces) with ``cloudpickle`` and unpickles them on load,
and unpickling can execute arbitrary Python. So only files you trust may be loaded.

:func:`resolve_policy` accepts, by default, only the project's own committed policies
(``hrc_gym/adversary/policies/*.zip``, shipped as package data), by name (``"none_approach"``)
or by a path inside that folder; any other path raises :class:`UntrustedPolicyError` unless
``trusted=True`` (``--trust`` on the command line) says the caller trusts the file.
"""
from __future__ import annotations

import json
from pathlib import Path

from hrc_gym.errors import HrcGymError

__all__ = ["POLICY_DIR", "UntrustedPolicyError", "resolve_policy", "load_policy", "policy_record", "committed_policies"]

POLICY_DIR = Path(__file__).resolve().parent / "policies"
ALGOS = ("ppo", "sac")


class UntrustedPolicyError(HrcGymError, ValueError):
    """A policy file outside the committed ones, loaded without ``trusted=True``."""


def committed_policies() -> list[str]:
    """Names of the committed policies (``<filter>_<scenario>``)."""
    return sorted(p.stem for p in POLICY_DIR.glob("*.zip"))


def resolve_policy(path: str | Path, trusted: bool = False) -> Path:
    """The file ``path`` names: a committed policy's name, or a path (refused unless it lies in
    :data:`POLICY_DIR` or ``trusted`` is true). ``FileNotFoundError`` if it does not exist."""
    text = str(path)
    if "/" not in text and "\\" not in text and not text.endswith(".zip"):
        p = POLICY_DIR / f"{text}.zip"
        if not p.is_file():
            raise FileNotFoundError(f"no committed policy {text!r}; committed: {', '.join(committed_policies()) or '(none)'}")
        return p
    p = Path(path).expanduser().resolve()
    if not trusted and p.parent != POLICY_DIR:
        raise UntrustedPolicyError(
            f"refusing to load {str(path)!r}: an SB3 zip unpickles Python objects, so loading it can run "
            f"code from the file. Only the committed policies in {POLICY_DIR} load by default; pass "
            "trusted=True (hrc-gym: --trust) if you trust this file")
    if not p.is_file():
        raise FileNotFoundError(f"policy file {str(path)!r} does not exist")
    return p


def policy_record(path: Path) -> dict:
    """The training record beside a policy (``<name>.json``), or ``{}``."""
    rec = Path(path).with_suffix(".json")
    return json.loads(rec.read_text()) if rec.is_file() else {}


def load_policy(path: str | Path, trusted: bool = False, algo: str | None = None):
    """Load an SB3 model (on the CPU) from a trusted file (:func:`resolve_policy`). ``algo``
    (``"ppo"``/``"sac"``) defaults to the record's, else ``"ppo"``.

    Security: this unpickles the file's Python objects (module docstring)."""
    p = resolve_policy(path, trusted=trusted)
    algo = algo or policy_record(p).get("algo", "ppo")
    if algo not in ALGOS:
        from hrc_gym.errors import UnknownNameError

        raise UnknownNameError("algorithm", algo, ALGOS)
    from stable_baselines3 import PPO, SAC

    return (PPO if algo == "ppo" else SAC).load(str(p), device="cpu")
