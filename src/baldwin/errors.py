"""User-facing errors: the CLI prints their one-line message and exits with code 2."""


class BaldwinError(Exception):
    """A problem with the user's input (config, genome file, seed, run directory), not a bug."""


class ConfigError(BaldwinError):
    """A scenario or run configuration is malformed or out of range."""
