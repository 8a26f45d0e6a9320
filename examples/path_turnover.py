"""How many contacts change state between consecutive steps of an updated load path
(docs/load-path.md, Speed).

    python examples/path_turnover.py examples/scenes/path-10000.toml
    granet run -v --out path.json examples/scenes/path-10000.toml 2> path.log
    python examples/path_turnover.py examples/scenes/path-10000.toml --log path.log

Keeps every step with `[outputs] path_frames`, matches the contacts of consecutive steps by
their particles, and prints one row a step: the contacts solid at the step, those that went
from solid to broken and from broken to solid since the step before, those that are or were
undecided, all those changes, and the contacts made and lost before the step. Contacts within one wall group
are not counted. With `--log`, the stderr of `granet run -v` on the same scene, two more
columns: the solid rows and ε of the projection of the warm start (the previous step's answer)
at the step, before its interior point runs.
"""

import re
import sys

import granet


def states_by_pair(frame):
    return {
        (min(int(i), int(j)), max(int(i), int(j))): state
        for (i, j), state in zip(frame["edges"], frame["states"])
        if state != "in_group"
    }


def warm_projections(log_path):
    """Step → (solid rows, ε) of the first projection of the step, when it precedes the
    step's interior point (a warm start)."""
    warm, step, ran = {}, None, False
    with open(log_path) as f:
        for line in f:
            m = re.search(r"load path: step (\d+) of", line)
            if m:
                step, ran = int(m.group(1)), False
            elif "interior point:" in line:
                ran = True
            elif "projection:" in line and step is not None and not ran and step not in warm:
                m = re.search(r"(\d+) solid, ε (\S+)", line)
                warm[step] = (int(m.group(1)), m.group(2).rstrip(","))
    return warm


def rows(result):
    frames = sorted(result._core.path_frames(), key=lambda f: int(f["step"]))
    path = result.path
    for before, after in zip(frames, frames[1:]):
        k = int(after["step"])
        old, new = states_by_pair(before), states_by_pair(after)
        shared = old.keys() & new.keys()

        def change(a, b):
            return sum(1 for e in shared if old[e] == a and new[e] == b)

        undecided = sum(
            1 for e in shared if old[e] != new[e] and "undecided" in (old[e], new[e])
        )
        solid = sum(1 for s in new.values() if s == "solid")
        opened, closed = change("solid", "broken"), change("broken", "solid")
        yield (
            f"{k - 1}→{k}",
            solid,
            opened,
            closed,
            undecided,
            opened + closed + undecided,
            int(path["made"][k - 1]),
            int(path["lost"][k - 1]),
        )


def main(scene_path, log_path=None):
    warm = warm_projections(log_path) if log_path else None
    scene = granet.Scene.from_file(scene_path)
    data = scene.to_dict()
    steps = int(data["effects"]["steps"])
    data["outputs"]["path_frames"] = list(range(1, steps + 1))
    result = granet.Scene.from_dict(data).solve()
    head = (
        "| steps | solid | solid → broken | broken → solid | to or from undecided "
        "| changes | made | lost |"
    )
    if warm is not None:
        head += " warm projection: solid rows | its ε |"
    print(head)
    print("|---" * head.count(" | ") + "|---|")
    for row in rows(result):
        cells = [str(c) for c in row]
        if warm is not None:
            k = int(cells[0].split("→")[1])
            cells += [str(c) for c in warm.get(k, ("", ""))]
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    args = sys.argv[1:]
    log = None
    if "--log" in args:
        i = args.index("--log")
        log = args[i + 1]
        del args[i : i + 2]
    main(args[0] if args else "examples/scenes/path-10000.toml", log)
