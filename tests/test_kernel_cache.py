"""The compiled kernels' disk cache (:func:`frisbee_gym.physics.jit.njit_cached`) follows every source a kernel
imports: after an edit of a helper module the kernel is compiled again on the next import and computes
with the new code, and an unchanged tree loads it from the cache.

numba's own ``cache=True`` stamps an entry with its defining file only; a kernel that inlines a helper
from another module then keeps the old machine code (numba issue #1833). A toy package shows both: the
same kernel cached both ways, one module constant edited between two processes.
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import frisbee_gym
from frisbee_gym.physics.jit import njit_cached, source_closure

REPO = Path(__file__).resolve().parents[1]
PACKAGE = Path(frisbee_gym.__file__).resolve().parent

TOY = {
    "toy/__init__.py": "",
    "toy/consts.py": "SCALE = 2.0\n",
    "toy/unrelated.py": "VALUE = 1.0\n",
    "toy/helpers.py": (
        "from frisbee_gym.physics.jit import njit_cached\n\n"
        "from .consts import SCALE\n\n\n"
        "@njit_cached(inline='always')\n"
        "def scaled(x):\n"
        "    return SCALE * x\n"
    ),
    "toy/kernel.py": (
        "from numba import njit\n\n"
        "from frisbee_gym.physics.jit import njit_cached\n\n"
        "from .helpers import scaled\n\n\n"
        "@njit_cached()\n"
        "def kernel(x):\n"
        "    return scaled(x) + 1.0\n\n\n"
        "@njit(cache=True)\n"
        "def plain(x):\n"
        "    return scaled(x) + 1.0\n"
    ),
}

PROBE = (
    "import json\n"
    "from toy.kernel import kernel, plain\n"
    "r = dict(kernel=kernel(1.0), plain=plain(1.0), hits=sum(kernel.stats.cache_hits.values()),\n"
    "         misses=sum(kernel.stats.cache_misses.values()))\n"
    "print(json.dumps(r))\n"
)


def _run(root: Path) -> dict:
    """A fresh process imports the toy package and calls both kernels once."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["PYTHONPATH"] = os.pathsep.join([str(root), str(REPO)])
    out = subprocess.run([sys.executable, "-c", PROBE], cwd=root, env=env, capture_output=True, text=True,
                         timeout=120, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_an_edited_helper_module_recompiles_the_kernel_and_an_unchanged_tree_reuses_it(tmp_path):
    for name, text in TOY.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    first = _run(tmp_path)
    assert first == dict(kernel=3.0, plain=3.0, hits=0, misses=1)  # compiled and saved

    (tmp_path / "toy/unrelated.py").write_text("VALUE = 2.0\n")  # not imported by the kernel
    assert _run(tmp_path) == dict(kernel=3.0, plain=3.0, hits=1, misses=0)  # loaded from the cache

    (tmp_path / "toy/consts.py").write_text("SCALE = 3.0\n")  # the helper's constant
    edited = _run(tmp_path)
    assert edited["kernel"] == 4.0 and edited["misses"] == 1 and edited["hits"] == 0  # compiled anew
    assert edited["plain"] == 3.0, "numba's own cache no longer misses this edit: njit_cached may be unneeded"
    assert _run(tmp_path) == dict(kernel=4.0, plain=3.0, hits=1, misses=0)


def test_flight_and_arm_kernels_are_keyed_on_the_physics_files_they_reach():
    """The real kernels' keys cover the modules whose code or constants they compile in (coefficients'
    post-stall constants, frames' release state, the arm's model, release and generated equations), and
    not the Python-side modules (flight.py, result.py) whose edits need no compile."""
    phys = PACKAGE / "physics"
    drivers = source_closure(phys / "kernels/drivers.py", "frisbee_gym.physics.kernels.drivers")
    want = {phys / "coefficients.py", phys / "frames.py"} | {
        phys / "kernels" / f"{m}.py" for m in ("records", "aerodynamics", "rhs", "stepping", "integrators")}
    assert want <= set(drivers)
    assert not {phys / "flight.py", phys / "result.py", phys / "__init__.py"} & set(drivers)
    loads = source_closure(phys / "kernels/loads.py", "frisbee_gym.physics.kernels.loads")
    assert {phys / "coefficients.py", phys / "kernels/aerodynamics.py"} <= set(loads)
    arm = PACKAGE / "arm"
    step = source_closure(arm / "step.py", "frisbee_gym.arm.step")
    assert {arm / "model.py", arm / "release.py", arm / "kinematics.py", arm / "_generated_arm.py",
            arm / "params.py", phys / "frames.py", phys / "disc.py"} <= set(step)


def _cached_by_numba(tree: ast.Module) -> bool:
    """Whether a decorator in the module calls njit/jit with cache=True (numba's own stamp)."""
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef):
            for d in node.decorator_list:
                if isinstance(d, ast.Call) and any(k.arg == "cache" for k in d.keywords):
                    return True
    return False


def test_numba_caches_only_modules_that_import_nothing_of_the_package():
    """A function cached by numba's own ``cache=True`` is stale-proof only if its file imports nothing
    else of the package (the generated arm equations); every other cached kernel uses njit_cached."""
    for f in sorted(PACKAGE.rglob("*.py")):
        if _cached_by_numba(ast.parse(f.read_text())):
            module = ".".join(f.relative_to(PACKAGE.parent).with_suffix("").parts)
            assert source_closure(f, module) == (f,), f"{f}: use frisbee_gym.physics.jit.njit_cached"


def test_the_cache_option_is_refused():
    with pytest.raises(ValueError, match="cache"):
        njit_cached(cache=False)
