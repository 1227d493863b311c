"""Command-line interface: one module per subcommand, imported only when that command runs."""
