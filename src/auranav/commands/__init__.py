"""One module per ``auranav`` subcommand; each exposes ``register(subparsers)``."""
