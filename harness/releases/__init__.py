"""Engine releases: the lock CI passed with, isolated environments per release, the version
report across releases and the bisection that names the release that changed a result.

- ``lock``: the lock file (``constraints.txt``), the installed versions against it;
- ``registry``: which releases of an engine the package index offers;
- ``environment``: one cached virtual environment per engine release;
- ``study``: the cross-check run in each release's environment, its outcome;
- ``report``: the version report (table, flags, plots, recording);
- ``bisect``: the first release at which a metric moves beyond its tolerance.
"""
