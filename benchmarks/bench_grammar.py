"""How often a program a real engine generates from the exported grammar checks clean.

For each engine (llguidance, XGrammar) × format (Lark, GBNF) × scene, draw programs character by
character under the engine's mask (uniform among the allowed characters; lilo_dsl/planner/engines.py)
from the grammar specialised to the scene and the libero library, and check each against its scene.

    .venv/bin/python benchmarks/bench_grammar.py [--programs N] [--scenes a,b,c] [--json]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import time
from pathlib import Path

from lilo_dsl.check import check_text
from lilo_dsl.planner.emit import to_gbnf, to_lark
from lilo_dsl.planner.engines import engine, sample
from lilo_dsl.planner.specialise import specialise
from lilo_dsl.scene import load_scene
from lilo_dsl.skills import load_library
from lilo_dsl.worlds import Worlds

ROOT = Path(__file__).resolve().parent.parent


def main(argv: list[str] | None = None) -> int:
    """Generate, check, print the figures."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--programs", type=int, default=1000, help="programs per engine × format × scene")
    ap.add_argument("--scenes", default="stove_moka,kitchen_org,two_mugs")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    library = load_library(ROOT / "skills" / "libero.yaml")
    worlds = Worlds()
    rows = []
    for scene_name in args.scenes.split(","):
        path = ROOT / "tasks" / "scenes" / f"{scene_name}.yaml"
        model = specialise(library, load_scene(path))
        for name in ("llguidance", "xgrammar"):
            if importlib.util.find_spec(name) is None:
                print(f"bench_grammar: {name} is not installed; skipped", file=sys.stderr)
                continue
            for fmt in ("lark", "gbnf"):
                t0 = time.perf_counter()
                loaded = engine(name, fmt, to_lark(model) if fmt == "lark" else to_gbnf(model))
                clean = unfinished = chars = 0
                for seed in range(args.programs):
                    text = sample(loaded, seed)
                    if text is None:
                        unfinished += 1
                        continue
                    chars += len(text)
                    result = check_text(text, worlds=worlds, scene_path=path)
                    clean += result.ok and not result.diagnostics
                rows.append(
                    {
                        "scene": scene_name,
                        "engine": name,
                        "format": fmt,
                        "programs": args.programs,
                        "clean": clean,
                        "unfinished": unfinished,
                        "mean_chars": round(chars / max(1, args.programs - unfinished)),
                        "seconds": round(time.perf_counter() - t0, 1),
                    }
                )
                r = rows[-1]
                if not args.json:
                    share = 100 * r["clean"] / max(1, r["programs"])
                    print(
                        f"{scene_name:<12} {name:<11} {fmt:<5} {r['clean']:>5}/{r['programs']}"
                        f" clean ({share:.1f}%)"
                        f"  unfinished {unfinished}  mean {r['mean_chars']} chars  [{r['seconds']} s]"
                    )
    if args.json:
        print(json.dumps(rows, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
