"""fusegraph.Pipeline: a pipeline stepped sample by sample from Python (fusegraph::Pipeline)."""

import os

from . import _core


class Input:
    """A host input (``node.port`` of an ``input`` node); from Pipeline.input()."""

    def __init__(self, pipeline, name, dim):
        self._p, self.name, self.dim = pipeline, name, dim

    def set(self, values, stamp=None):
        """Stages ``dim`` values for the next step, stamped ``stamp`` (s) or the step's time.
        None (or a NaN component) makes the port invalid for that step."""
        self._p.set(self.name, values, stamp)

    def set_invalid(self):
        self._p.set(self.name, None)


class Output:
    """An output port (``node.port``); from Pipeline.output()."""

    def __init__(self, pipeline, name, dim):
        self._p, self.name, self.dim = pipeline, name, dim

    def value(self):
        """The port's value after the last step (a numpy array), or None when invalid."""
        return self._p.value(self.name)


class Pipeline:
    """A pipeline whose clock is an ``input`` node, stepped by the host.

    ``config_or_yaml_text``: a YAML file, or YAML text (relative paths then resolve against the
    working directory). ``overrides``: ``node.param=value``, as ``fusegraph run --set``."""

    def __init__(self, config_or_yaml_text, overrides=()):
        if isinstance(overrides, str):
            raise TypeError("overrides: a list of 'node.param=value', not one string")
        self._core = _core.Pipeline(os.fspath(config_or_yaml_text), [str(o) for o in overrides])

    def input(self, name):
        """The input ``node.port`` (or ``node`` when it has one port)."""
        return Input(self, *self._core.input(name))

    def output(self, name):
        """The output ``node.port``; resolve outputs before the first step."""
        return Output(self, *self._core.output(name))

    def input_names(self):
        return self._core.input_names()

    def set(self, name, values, stamp=None):
        """Stages values for input ``name`` for the next step (None: invalid)."""
        self._core.set(name, values, None if stamp is None else float(stamp))

    def step(self, t):
        """One cycle at time ``t`` (s); False when skipped (t not after the previous step's)."""
        return self._core.step(float(t))

    def value(self, name):
        """Output ``name`` after the last step as a numpy array, or None when invalid."""
        return self._core.value(name)

    def run_arrays(self, t, inputs, outputs):
        """Steps once per ``t[k]`` with ``inputs[name][k]`` ((N, dim) arrays; a NaN makes that
        sample invalid) and returns {name: (N, dim) array} of ``outputs`` after each step, NaN
        rows where invalid or where a step was skipped. The loop runs without the GIL."""
        return self._core.run_arrays(t, dict(inputs), list(outputs))

    def reset(self):
        self._core.reset()

    def finish(self):
        """After the last step: nodes commit their outputs (a csv_sink renames its file)."""
        self._core.finish()

    def summary(self):
        """{samples, seconds, text, reports: {node: [(name, count, note)]}}."""
        return self._core.summary()

    def describe(self):
        return self._core.describe()
