"""Every solver of the comparison, one module each, behind one call shape (:mod:`..solve`): an optional one
that is not installed is skipped with its install hint, the rest still run."""

from __future__ import annotations

import importlib
from typing import Dict, List, Sequence

from ..solve import SolverSpec, always
from . import analytic_3r, cmlarm_batched, cmlarm_controller, exhaustive, ikpy_chain, rtb_lm, trac_ik

SOLVERS: Dict[str, SolverSpec] = {s.name: s for s in [
    SolverSpec("cmlarm-resonator", None, "", always, cmlarm_controller.make("resonator")),
    SolverSpec("cmlarm-hopfield", None, "", always, cmlarm_controller.make("hopfield")),
    SolverSpec("cmlarm-resonator-batched", None, "", always, cmlarm_batched.make("resonator"), batched=True),
    SolverSpec("cmlarm-hopfield-batched", None, "", always, cmlarm_batched.make("hopfield"), batched=True),
    SolverSpec("exhaustive", None, "", exhaustive.small, exhaustive.make),
    SolverSpec("analytic-3r", None, "", analytic_3r.three_segments, analytic_3r.make),
    SolverSpec("rtb-lm", "roboticstoolbox", "pip install roboticstoolbox-python (or: pip install .[compare])",
               always, rtb_lm.make),
    SolverSpec("ikpy", "ikpy", "pip install ikpy (or: pip install .[compare])", always, ikpy_chain.make),
    SolverSpec("trac-ik", "pytracik", "pip install pytracik (or: pip install .[compare])", always, trac_ik.make),
]}

#: Not a solver: the timing of a torchhd resonator loop against cmlarm's (`torchhd_timing`).
TORCHHD = "torchhd"
TORCHHD_HINT = "pip install torch-hd (CPU torch: pip install torch --index-url <the PyTorch CPU index> first)"

#: Solvers asked about that have no package on PyPI for this interpreter, with the reason.
UNAVAILABLE = {"kdl": "KDL's Python bindings (PyKDL) come with ROS or Debian's python3-pykdl, built for the "
                      "system interpreter, not from PyPI; TRAC-IK (trac-ik) runs KDL's Newton-Raphson solver as one "
                      "of its two threads"}


def installed(name: str) -> str:
    """"" when the solver can run here, else the message with its install hint."""
    if name in UNAVAILABLE:
        return f"{name}: not installable from the package registries: {UNAVAILABLE[name]}"
    module, hint = (TORCHHD, TORCHHD_HINT) if name == TORCHHD else (SOLVERS[name].module, SOLVERS[name].hint)
    if module is None:
        return ""
    try:
        importlib.import_module(module)
    except Exception as err:  # an import error of any kind: not usable here
        return f"{name}: not installed ({type(err).__name__}: {err}); {hint}"
    return ""


def check_solvers(names: Sequence[str]) -> List[str]:
    known = list(SOLVERS) + [TORCHHD] + list(UNAVAILABLE)
    for n in names:
        if n not in known:
            raise ValueError(f"solvers: unknown solver {n!r}; known: {', '.join(known)}")
    return list(dict.fromkeys(names))

