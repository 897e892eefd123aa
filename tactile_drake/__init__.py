"""tactile_drake: a Drake simulation of a multi-fingered humanoid arm with optical
three-axis tactile sensors, reproducing Yussof, Ohka et al."""
