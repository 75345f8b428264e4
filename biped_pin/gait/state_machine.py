"""The step state machine of Fig. 4.13, section 4.2.2."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from biped_pin.errors import InvalidInput, InvalidParameter

STATE_NAMES = {
    0: "initial posture; parameters and the number of steps set",
    1: "first step, right leg in support",
    2: "change of base (double support): left leg in support, counter + 1",
    3: "final step, left leg in support, back to the initial posture",
    4: "step, left leg in support",
    5: "change of base: right leg in support, counter + 1",
    6: "final step, right leg in support, back to the initial posture",
    7: "step, right leg in support",
    8: "change of base: left leg in support, counter + 1",
}
"""The states of Fig. 4.13, in the thesis's words."""

STEP_STATES = {1: ("first", "right"), 3: ("final", "left"), 4: ("middle", "left"),
               6: ("final", "right"), 7: ("middle", "right")}
SWAP_STATES = (2, 5, 8)


@dataclass
class StepStateMachine:
    """Fig. 4.13 as an explicit machine: ``advance()`` moves to the next state.

    Attributes:
        n_steps: The number of steps set in state 0 (changes of base to make).
        state: The current state, 0-8.
        counter: The step counter of states 2, 5 and 8.
        transitions: (time [s], from, to) for every transition taken.
        finished: True once the machine is back in state 0 after a final step.
    """

    n_steps: int
    state: int = 0
    counter: int = 0
    transitions: list[tuple[float, int, int]] = field(default_factory=list)
    finished: bool = False

    def __post_init__(self) -> None:
        if isinstance(self.n_steps, bool) or not isinstance(self.n_steps, (int, np.integer)) or self.n_steps < 1:
            raise InvalidParameter(f"n_steps = {self.n_steps!r}, expected a whole number >= 1")

    def next_state(self) -> int:
        """The state Fig. 4.13 leads to from the current one."""
        s = self.state
        if s == 0:
            return 1
        if s in (1, 4, 7):
            return {1: 2, 4: 5, 7: 8}[s]
        if s in (3, 6):
            return 0
        # 2, 5, 8: the counter was just incremented on entering; compare it.
        if s in (2, 8):
            return 3 if self.counter == self.n_steps else 4
        return 6 if self.counter == self.n_steps else 7  # s == 5

    def advance(self, t: float) -> int:
        """Take the next transition at time t [s]; returns the new state."""
        if self.finished:
            raise InvalidInput("the walk is over: the machine is back in state 0")
        new = self.next_state()
        if self.state in (3, 6):
            self.finished = True
        if new in SWAP_STATES:
            self.counter += 1
        self.transitions.append((float(t), self.state, new))
        self.state = new
        return new

    def sequence(self) -> list[int]:
        """The states a walk of ``n_steps`` visits, without changing this machine."""
        m = StepStateMachine(self.n_steps)
        seq = [0]
        while not m.finished:
            seq.append(m.advance(0.0))
        return seq


__all__ = ["STATE_NAMES", "STEP_STATES", "SWAP_STATES", "StepStateMachine"]
