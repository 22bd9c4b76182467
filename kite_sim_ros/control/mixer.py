"""Soft switching between controller outputs (Mixer_3CH / Mixer_2CH of thesis Appendix G).

Channels 1… each have a weight that ramps towards 1 at 1/t_blend while selected and towards 0
otherwise; channel 0 takes what is left. Only one channel is selected at a time, so the weights
stay in [0, 1] and sum to 1, and the output moves continuously when the selection changes.
"""
from __future__ import annotations

from .tracking_pid import saturate


class Mixer:
    """A cross-fade of n inputs; calc_output is pure, update(selected) advances the weights."""

    def __init__(self, n_channels: int, t_blend: float, dt: float):
        if n_channels < 2 or not t_blend > 0.0 or not dt > 0.0:
            raise ValueError("Mixer: needs at least 2 channels, t_blend > 0 and dt > 0")
        self.n_channels, self.t_blend, self.dt = n_channels, t_blend, dt
        self.reset()

    def reset(self, selected: int = 0) -> None:
        """All weight on `selected` at once (no blend)."""
        self._check(selected)
        self.extra_weights = tuple(1.0 if k == selected else 0.0 for k in range(1, self.n_channels))

    def _check(self, selected: int) -> None:
        if not 0 <= selected < self.n_channels:
            raise ValueError(f"Mixer: channel {selected} does not exist (0..{self.n_channels - 1})")

    def weights(self) -> tuple[float, ...]:
        """The weight of every channel, channel 0 first."""
        return (1.0 - sum(self.extra_weights),) + self.extra_weights

    def calc_output(self, *inputs: float) -> float:
        """The weighted sum of the inputs, one per channel."""
        if len(inputs) != self.n_channels:
            raise ValueError(f"Mixer: {self.n_channels} inputs expected (got {len(inputs)})")
        return sum(w * x for w, x in zip(self.weights(), inputs))

    def next_weights(self, selected: int) -> tuple[float, ...]:
        """The extra weights after one step towards `selected` (pure)."""
        self._check(selected)
        step = self.dt / self.t_blend
        return tuple(saturate(w + (step if k == selected else -step), 0.0, 1.0)
                     for k, w in enumerate(self.extra_weights, start=1))

    def update(self, selected: int) -> None:
        """One control step of blending towards channel `selected`."""
        self.extra_weights = self.next_weights(selected)
