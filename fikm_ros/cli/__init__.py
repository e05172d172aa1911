"""The ``fikm`` command line."""
