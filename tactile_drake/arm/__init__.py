"""The arm: its geometry (link lengths, joint names, dome layout on the fingers),
closed-form IK and the paper's frame chain (seed 000 eqs. 3-10). No project imports
but each other."""
