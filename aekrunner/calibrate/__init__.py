"""`aek calibrate`: light thresholds, colour hue ranges and odometry parameters from logs.

``logs`` reads the CSV formats (of `aek run` and of the real robot) with precise errors and
names the blocks of a run's trace, ``light``, ``color`` and ``odometry`` compute, ``command`` is
the CLI.
"""
