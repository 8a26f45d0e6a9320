"""``granet fuzz`` and ``granet stress`` with their cases on Dask give the single-machine answer."""

from __future__ import annotations

import json
import subprocess
import sys
from typing import Any

import pytest

pytest.importorskip("dask.distributed")

from dask.distributed import Client, LocalCluster  # noqa: E402

from granet import campaigns  # noqa: E402

TIMINGS = {"seconds", "slowest", "threads"}


def without_timings(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: without_timings(v) for k, v in value.items() if k not in TIMINGS}
    if isinstance(value, list):
        return [without_timings(v) for v in value]
    return value


def command(*args: str) -> dict[str, Any]:
    out = subprocess.run([sys.executable, "-m", "granet", *args, "--json"], capture_output=True,
                         text=True)
    assert out.returncode in (0, 1), out.stderr
    return json.loads(out.stdout)  # type: ignore[no-any-return]


@pytest.fixture(scope="module")
def client() -> Any:
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster, Client(cluster) as c:
        yield c


def test_fuzz_on_dask_is_the_command_s_campaign(client: Any) -> None:
    mine = campaigns.fuzz(24, 3, client=client, max_side=5, d_probes=3)
    assert "granet fuzz: 24 cases, seed 3" in mine.pop("summary")
    theirs = command("fuzz", "--cases", "24", "--seed", "3", "--max-side", "5")
    # The command line's default probes 32 passing cases; compare the cases themselves.
    for campaign in (mine, theirs):
        campaign.pop("d_probe")
    assert mine["threads"] == 2
    assert without_timings(mine) == without_timings(theirs)


def test_stress_on_dask_is_the_command_s_count(client: Any) -> None:
    mine = campaigns.stress(30, 5, client=client)
    assert "cases" in mine.pop("table")
    assert mine.pop("passed") == (mine["crashes"] == 0 and mine["kkt_failures"] == 0
                                  and mine["uncertified"] == 0)
    theirs = command("stress", "--cases", "30", "--seed", "5")
    assert without_timings(mine) == without_timings(theirs)
    assert sum(mine["statuses"].values()) + mine["crashes"] + sum(mine["errors"].values()) == 30


def test_bad_settings_are_value_errors(client: Any) -> None:
    with pytest.raises(ValueError, match="fuzz.max_side"):
        campaigns.fuzz(4, 0, client=client, max_side=2)
    with pytest.raises(ValueError, match="stress.cases"):
        campaigns.stress(-1, client=client)
    with pytest.raises(ValueError, match="unknown field"):
        campaigns.stress(3, client=client, nonsense=1)
    assert campaigns.main(["fuzz", "--cases", "2", "--drop", "nonsense", "--workers", "1"]) == 2
