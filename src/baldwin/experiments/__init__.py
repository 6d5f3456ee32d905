"""Experiments on evolved, hand-set or scripted learners: the test protocol of 4.2.1, the scripted
baselines and task design, learnability, the generalisation study and its scales, the β-zone check,
the benchmark and the calibration of the open constants."""
