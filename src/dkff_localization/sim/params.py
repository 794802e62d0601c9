"""Typed, validated access to the simulator's parameter dict: a bad or misspelt key is one clear error."""
import numpy as np


class ConfigError(ValueError):
    """A simulator parameter is missing, malformed or unknown; the message names it (e.g. sensors.gps.rate_hz)."""


class Section:
    """A dict section with a dotted name; remembers which keys were read so unknown ones can be reported."""

    def __init__(self, d, where):
        if d is None:
            d = {}
        if not isinstance(d, dict):
            raise ConfigError(f"{where}: must be a dict, got {d!r}")
        self.d, self.where, self.used, self.children = d, where, set(), []

    def _name(self, key):
        return f"{self.where}.{key}" if self.where else key

    def fail(self, key, problem):
        raise ConfigError(f"{self._name(key)}: {problem}")

    def raw(self, key, default=None):
        self.used.add(key)
        return self.d.get(key, default)

    def number(self, key, default, minimum=None, positive=False):
        value = self.raw(key, default)
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise ConfigError(f"{self._name(key)}: must be a number, got {value!r}") from None
        if not np.isfinite(value):
            raise ConfigError(f"{self._name(key)}: must be finite, got {value}")
        if positive and value <= 0.0:
            raise ConfigError(f"{self._name(key)}: must be > 0, got {value}")
        if minimum is not None and value < minimum:
            raise ConfigError(f"{self._name(key)}: must be >= {minimum}, got {value}")
        return value

    def probability(self, key, default):
        value = self.number(key, default, minimum=0.0)
        if value > 1.0:
            raise ConfigError(f"{self._name(key)}: must be a probability in [0, 1], got {value}")
        return value

    def boolean(self, key, default):
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise ConfigError(f"{self._name(key)}: must be true or false, got {value!r}")
        return value

    def text(self, key, default, choices=None):
        value = self.raw(key, default)
        if not isinstance(value, str) or (choices is not None and value not in choices):
            expected = f"one of {list(choices)}" if choices else "a string"
            raise ConfigError(f"{self._name(key)}: must be {expected}, got {value!r}")
        return value

    def vector(self, key, default, n):
        value = self.raw(key, default)
        try:
            arr = np.asarray(value, dtype=float).reshape(n)
        except (TypeError, ValueError):
            raise ConfigError(f"{self._name(key)}: must be a list of {n} numbers, got {value!r}") from None
        if not np.all(np.isfinite(arr)):
            raise ConfigError(f"{self._name(key)}: must be finite, got {value!r}")
        return arr

    def strings(self, key, default):
        value = self.raw(key, default)
        if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
            raise ConfigError(f"{self._name(key)}: must be a list of strings, got {value!r}")
        return list(value)

    def windows(self, key):
        """A list of [start_s, end_s] time windows (e.g. GPS outages)."""
        value = self.raw(key, []) or []
        out = []
        for w in value if isinstance(value, (list, tuple)) else [None]:
            try:
                t0, t1 = (float(v) for v in w)
            except (TypeError, ValueError):
                raise ConfigError(f"{self._name(key)}: must be a list of [start_s, end_s] pairs, got {value!r}") \
                    from None
            if not (np.isfinite(t0) and np.isfinite(t1) and t1 >= t0):
                raise ConfigError(f"{self._name(key)}: window {w!r} needs finite start_s <= end_s")
            out.append((t0, t1))
        return out

    def section(self, key):
        self.used.add(key)
        child = Section(self.d.get(key), self._name(key))
        self.children.append(child)
        return child

    def check_unused(self):
        """Raises ConfigError for keys nobody read (typos), recursively."""
        unknown = sorted(set(self.d) - self.used)
        if unknown:
            raise ConfigError(f"{self._name(unknown[0])}: unknown parameter")
        for child in self.children:
            child.check_unused()


def deep_merge(base, override):
    """A copy of dict `base` with `override` merged in (dicts recursively, everything else replaced)."""
    out = dict(base)
    for k, v in (override or {}).items():
        out[k] = deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out
