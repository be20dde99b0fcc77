"""Benchmark: what the verified runtime cache costs per load.

For the 737 at condition VI (bare airframe): the median time of ``build_runtime`` on a
cache hit (the manifest read, every file's SHA-256, the top file parsed for sockets), of
``runtime_cache.check_entry`` alone, of a rebuild (the entry removed before each call),
and of a whole ``Session`` load for scale. Runs in a private temporary cache.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile

from _bench import median_ms


def main(argv: list[str]) -> int:
    repeat = int(argv[0]) if argv else 30
    cache = tempfile.mkdtemp(prefix="jsblin-bench-cache.")
    os.environ["JSBLIN_CACHE"] = cache
    try:
        from jsblin.aircraft import build_runtime, named_condition, resolve_config
        from jsblin.runtime_cache import MANIFEST, check_entry
        from jsblin.session import Session

        config, root = resolve_config("737")
        cond = named_condition(config, "VI")
        rt = build_runtime(config, root, cond, "off")
        spec = json.loads((rt.root / MANIFEST).read_text())["spec"]
        top = f"aircraft/{rt.model}/{rt.model}.xml"

        def rebuild():
            shutil.rmtree(rt.root)
            build_runtime(config, root, cond, "off")

        rows = [
            ("build_runtime, cache hit (verified)", median_ms(lambda: build_runtime(config, root, cond, "off"), repeat)),
            ("check_entry alone", median_ms(lambda: check_entry(rt.root, spec, top), repeat)),
            ("build_runtime, entry rebuilt", median_ms(rebuild, repeat)),
            ("Session load (cache hit)", median_ms(lambda: Session(config, root, cond, "off"), max(3, repeat // 5))),
        ]
        for label, ms in rows:
            print(f"{label:40s} {ms:8.2f} ms")
    finally:
        shutil.rmtree(cache, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
