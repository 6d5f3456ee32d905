"""The project's learners and worlds inside ARGoS3, the thesis's simulator (docs/argos.md): find an
install and build the integration (install.py), write an experiment (experiment.py), run a lifetime
(lifetime.py) and compare both simulators on a run's elites (compare.py)."""
