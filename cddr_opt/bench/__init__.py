"""The ``cddr-bench`` command line: subcommands ``paper``, ``methods`` and ``workspace``."""
