"""The experiment runner: the ``icarus`` command line, experiment files, run folders and sweeps.

It depends on the agent (``icarus``), the environments (``envs``), the baselines and the
subsumption stack; none of those depends on it. ``lab.run.experiment`` reads experiment files,
``lab.run.training`` fills a run folder (``lab.run.run_folder``), ``lab.measure.evaluation`` measures driving,
``lab.run.sweep`` runs many trainings for ``lab.experiments.comparison`` and ``lab.experiments.reproduction``.
"""
