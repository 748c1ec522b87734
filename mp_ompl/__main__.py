"""``python -m mp_ompl`` runs the ``mp-ompl`` console script."""

from mp_ompl.cli import console_main

console_main()
