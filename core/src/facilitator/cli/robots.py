"""``facilitator robots``: the robot backends installed, and where each comes from."""

import argparse


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register the command."""
    return sub.add_parser("robots", help="list the robot backends 'facilitator run' can use")


def run(args: argparse.Namespace) -> int:
    """Print one line per backend; a plugin that failed to register is reported after them."""
    import sys

    from facilitator.plugins import default_host

    host = default_host()
    backends = host.robot_backends()
    width = max(len(name) for name in backends)
    for entry in backends.values():
        print(f"{entry.name:<{width}}  {entry.summary}  (plugin {entry.plugin})")
    for failure in host.failures:
        print(f"facilitator: warning: plugin {failure.name!r}: {failure.error}", file=sys.stderr)
    return 0
