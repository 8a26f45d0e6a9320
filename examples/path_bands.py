"""The micro-band table of docs/load-path.md from the result JSON of an updated load path.

    granet run --out bands.json examples/scenes/shear-box-bands.toml
    python examples/path_bands.py bands.json

One row a step: the broken contacts, the bands (connected sets of at least two broken contacts),
the largest band, the median band size and the broken contacts in no band.
"""

import json
import statistics
import sys


def rows(result):
    for step in result["path"]:
        bands = step["bands"]
        in_bands = sum(b["size"] for b in bands)
        if bands:
            big = bands[0]
            largest = (
                f"{big['size']}, {big['length']:.1f}, {big['width']:.1f}, "
                f"{big['orientation']:.0f}°"
            )
            median = f"{statistics.median(b['size'] for b in bands):g}"
        else:
            largest, median = "", ""
        yield (
            step["step"],
            f"{step['fraction']:.2f}",
            step["broken"],
            len(bands),
            largest,
            median,
            step["broken"] - in_bands,
        )


def main(path):
    with open(path) as f:
        result = json.load(f)
    print(
        "| step | fraction | broken | bands | largest: size, length, width, orientation "
        "| median band size | isolated broken contacts |"
    )
    print("|---|---|---|---|---|---|---|")
    for row in rows(result):
        print("| " + " | ".join(str(c) for c in row) + " |")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "bands.json")
