"""The command-line parser every `python -m ...` entry point uses.

argparse's own error is a usage block plus a message over several lines; ours is the one
line the rest of the project promises ("error: <problem>; <fix>") and exit status 2.
"""
from __future__ import annotations

import argparse
import sys


class DefaultsHelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """--help shows an option's default, except where there is none to show (None, or off for
    a flag), so that no help line ends in "(default: None)"."""

    def _get_help_string(self, action):
        return action.help if action.default in (None, False) else super()._get_help_string(action)


class ArgumentParser(argparse.ArgumentParser):
    def error(self, message: str):
        message = " ".join(message.split())
        print(f"error: {message}; see python -m {self.prog.removeprefix('python -m ')} --help", file=sys.stderr)
        sys.exit(2)
