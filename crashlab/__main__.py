"""``python -m crashlab``: the same command line as the ``crashlab`` console script."""

from crashlab.cli import cli

if __name__ == "__main__":
    cli()
