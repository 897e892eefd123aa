"""For the idle-tick tests: a PeriodicStep subclass that counts the steps it runs."""


def counting_steps(system_class):
    """A subclass of the PeriodicStep `system_class` whose `steps` counts its
    next_state calls (the ticks not skipped)."""

    class Counting(system_class):
        steps = 0

        def next_state(self, context, state):
            self.steps += 1
            return super().next_state(context, state)

    return Counting
