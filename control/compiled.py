"""A CasADi Function evaluated over preallocated NumPy arrays (no per-call allocation)."""

from __future__ import annotations

import casadi as ca
import numpy as np


class CompiledFunction:
    """``fn`` bound to one NumPy array per input and output (its non-zeros, CasADi order).

    Write the inputs in place (``inputs[name][...] = ...``), call :meth:`__call__`, read
    the outputs (``outputs[name]``). A FunctionBuffer evaluation costs little Python
    beyond the function's own work, unlike a dict call of a conic plugin
    (benchmarks/bench_control.py prints both).

    Args:
        fn: the function (its input and output names are the keys).
    """

    def __init__(self, fn: ca.Function) -> None:
        self.fn = fn
        self.inputs: dict[str, np.ndarray] = {
            fn.name_in(i): np.zeros(fn.nnz_in(i)) for i in range(fn.n_in())
        }
        self.outputs: dict[str, np.ndarray] = {
            fn.name_out(i): np.zeros(fn.nnz_out(i)) for i in range(fn.n_out())
        }
        self._buf, self._eval = fn.buffer()
        for i in range(fn.n_in()):
            self._buf.set_arg(i, memoryview(self.inputs[fn.name_in(i)]))
        for i in range(fn.n_out()):
            self._buf.set_res(i, memoryview(self.outputs[fn.name_out(i)]))

    def __call__(self) -> None:
        """Evaluate with the current inputs."""
        self._eval()
