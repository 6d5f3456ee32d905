"""`python -m baldwin` is the `baldwin` command."""

from baldwin.cli.app import main

main()
