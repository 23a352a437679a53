"""The ``shapemotion`` command line."""

from __future__ import annotations

import argparse

from shapemotion._version import __version__


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="shapemotion", description=__doc__)
    parser.add_argument("--version", action="version", version=f"shapemotion {__version__}")
    return parser


def main(argv=None) -> int:
    build_parser().parse_args(argv)
    return 0
