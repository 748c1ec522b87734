"""API reference pages, generated at build time from the package tree (mkdocs-gen-files).

One page per entry of :data:`PAGES`, each a mkdocstrings directive per public module found
on disk under the page's package (modules and packages whose name starts with ``_`` are
left out, and so are the sub-packages that have a page of their own). Walking the tree at
build time, rather than listing modules by hand, keeps the reference whole when modules
are added, split or renamed.
"""

from __future__ import annotations

from pathlib import Path

import mkdocs_gen_files

ROOT = Path(__file__).resolve().parent.parent

#: page -> (title, introduction, package, sub-packages documented on other pages).
PAGES: dict[str, tuple[str, str, str, tuple[str, ...]]] = {
    "mp_ompl": (
        "mp_ompl: the robot-agnostic core",
        "Motion primitives (Definition 1), their transfer functions (Definition 2), sets, "
        "costs, graphs, paths, exit tubes, the shipped problems and the distribution's "
        "errors. Nothing here knows a robot or imports OMPL.",
        "mp_ompl",
        ("mp_ompl.ompl", "mp_ompl.refine", "mp_ompl.identify", "mp_ompl.campaign"),
    ),
    "ompl": (
        "mp_ompl.ompl: the OMPL encoding and the planner",
        "Algorithm 1 as an `ompl.base.Planner` and the state space, control space, "
        "propagator, goal and projection that put a motion primitive graph on OMPL's "
        "`SimpleSetup`. See [The OMPL encoding](../concepts/ompl-encoding.md).",
        "mp_ompl.ompl",
        (),
    ),
    "refine": (
        "mp_ompl.refine: post-processing",
        "Node pruning, the CasADi NLP over every step's arguments and times, the paper's "
        "per-node constrained gradient descent, parallel searches and the verifier that "
        "re-propagates a refined path.",
        "mp_ompl.refine",
        (),
    ),
    "identify": (
        "mp_ompl.identify: identifying and certifying S",
        "Robot-agnostic identification: labels, ε, the exponential envelope (M, \u03b1), S in "
        "feature space, its certificate and the data file. See [The certificate's "
        "statistics](../concepts/certificate.md).",
        "mp_ompl.identify",
        (),
    ),
    "campaign": (
        "mp_ompl.campaign: seeded trials on Dask",
        "The campaign engine: seeded trials in-process or on a Dask cluster, written to one "
        "Parquet table with the stack that made it, resumable. See [Run a "
        "campaign](../tutorials/campaigns.md).",
        "mp_ompl.campaign",
        (),
    ),
    "robots": (
        "robots: what a robot is",
        "Robot descriptions (URDF location, joint, leg and foot names, limits, geometry) "
        "from which both the pinocchio and the MuJoCo model are built.",
        "robots",
        (),
    ),
    "control": (
        "control: control laws and primitives",
        "A quadruped's control laws on pinocchio, their motion primitives, the robot object "
        "passed down, and the robot's graph.",
        "control",
        (),
    ),
    "sim": (
        "sim: the robot in MuJoCo",
        "The robot in MuJoCo through dm-control: arenas, disturbances, state in pinocchio's "
        "convention, rendering.",
        "sim",
        (),
    ),
    "loco": (
        "loco: the closed loop",
        "Controllers, simulator and planner together: the executive, the planning hosts, "
        "the experiments, the campaigns, the identification system and the baselines, and "
        "most of the command line.",
        "loco",
        (),
    ),
}


def modules_of(package: str, skip: tuple[str, ...]) -> list[str]:
    """Dotted names of ``package`` and its public modules on disk, depth first."""
    base = ROOT.joinpath(*package.split("."))
    names = []
    for path in sorted(base.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if any(p.startswith("_") for p in parts) or parts[-1] == "__main__":
            continue
        dotted = ".".join(parts)
        if any(dotted == s or dotted.startswith(s + ".") for s in skip):
            continue
        names.append(dotted)
    return names


for _page, (_title, _intro, _package, _skip) in PAGES.items():
    _lines = [f"# {_title}", "", _intro, ""]
    for _module in modules_of(_package, _skip):
        _lines += [f"::: {_module}", ""]
    with mkdocs_gen_files.open(f"reference/{_page}.md", "w") as _f:
        _f.write("\n".join(_lines))
    mkdocs_gen_files.set_edit_path(f"reference/{_page}.md", "../gen_reference.py")
