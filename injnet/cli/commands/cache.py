"""``injnet cache``: show or clear the compiled models kept on disk."""

from __future__ import annotations

import argparse

from ...solver import cache


def add_parser(commands: argparse._SubParsersAction) -> None:
    cch = commands.add_parser("cache", help="the compiled models kept on disk",
                              description="Show or clear the cache of compiled models (machine "
                                          "code of a model's equations, made once per model) "
                                          "and of built models and starts (their DAE and "
                                          "their solves at t = 0, loaded by a warm run "
                                          "instead of being made again).")
    cch.add_argument("--clear", action="store_true",
                     help="remove every compiled and built model and kept start")
    cch.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    folder = args.config.cache
    if args.clear:
        count, size = cache.clear(folder)
        print(f"removed {count} compiled model{'s' if count != 1 else ''} "
              f"({size / 1e6:.1f} MB) from {folder}")
        return 0
    cache.usable(folder)  # a cache that is not safe to use says so (one line)
    entries = cache.entries(folder)
    kept = cache.entries(folder, cache.MODEL_SUFFIX)
    starts = cache.entries(folder, cache.START_SUFFIX)
    size = sum(path.stat().st_size for path in [*entries, *kept, *starts])
    print(f"{folder}: {len(entries)} compiled model{'s' if len(entries) != 1 else ''}, "
          f"{len(kept)} built model{'s' if len(kept) != 1 else ''} and {len(starts)} "
          f"start{'s' if len(starts) != 1 else ''} kept, {size / 1e6:.1f} MB "
          "(INJNET_CACHE moves it; injnet cache --clear empties it)")
    return 0
