"""`python -m baldwin` is the `baldwin` command."""

from baldwin.cli import main

main()
