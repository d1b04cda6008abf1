"""Safety campaigns: reproducible whatever executes them, statistics equal to an independent
recomputation, worst cases that reproduce, bad ranges refused naming the key.

The campaigns here are small (12 variations of turn90, three schemes) so the file runs in seconds;
the >= 1,000-variation comparison is a command (`mcbf campaign turn90 --n 1000`), not a test.
"""

import json
import logging
import math

import numpy as np
import pytest

from mcbf import campaign, cli
from mcbf import scenario as scenario_module
from mcbf.campaign.sampling import draw, overrides_of, parse_vary, variation_rng
from mcbf.simulation import simulate

N = 12
SEED = 7


def _min_clearance(run):
    return float(np.min(run.clearance))


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    """The reference campaign: one worker, in this process, written out with its histograms."""
    out = tmp_path_factory.mktemp("serial")
    doc = campaign.run_campaign("turn90", n=N, seed=SEED, workers=1, out=out, worst=3, show_progress=False)
    return out, doc


def _worst_files(out):
    return {p.name: p.read_text() for p in sorted((out / "worst").glob("*.toml"))}


def test_same_seed_same_document_on_one_worker_two_workers_and_a_cluster(serial, tmp_path):
    from dask.distributed import LocalCluster

    out1, doc1 = serial
    want = json.loads(json.dumps(campaign.strip_timing(doc1)))
    got_file = json.loads((out1 / "campaign.json").read_text())
    assert campaign.strip_timing(got_file) == want

    # Two local worker processes, another batching (results must not depend on either).
    doc2 = campaign.run_campaign(
        "turn90",
        n=N,
        seed=SEED,
        workers=2,
        batch=5,
        out=tmp_path / "two",
        worst=3,
        histograms=False,
        show_progress=False,
    )
    assert doc2["timing"]["executor"].startswith("dask LocalCluster") and doc2["timing"]["tasks"] == 3
    # A running scheduler, reached by its address like a remote cluster.
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.ERROR
    ) as lc:
        doc3 = campaign.run_campaign(
            "turn90",
            n=N,
            seed=SEED,
            cluster=lc.scheduler_address,
            batch=1,
            out=tmp_path / "cluster",
            worst=3,
            histograms=False,
            show_progress=False,
        )
    assert doc3["timing"]["executor"].startswith("dask cluster") and doc3["timing"]["tasks"] == N
    for doc in (doc2, doc3):
        got = json.loads(json.dumps(campaign.strip_timing(doc)))
        got["outputs"]["histograms"] = want["outputs"]["histograms"]  # not drawn here
        assert got == want
    assert _worst_files(tmp_path / "two") == _worst_files(out1) == _worst_files(tmp_path / "cluster")
    with np.load(out1 / "variations.npz") as a, np.load(tmp_path / "cluster" / "variations.npz") as b:
        for key in ("drawn", "values_msttr_multi-cbf", "values_ssttr_ecbf", "values_ssttr_multi-cbf"):
            assert a[key].shape[0] == N and np.array_equal(a[key], b[key], equal_nan=True)


def test_document_has_the_documented_keys_and_a_different_seed_differs(serial):
    _, doc = serial
    assert doc["scenario"] == "turn90" and doc["n"] == N and doc["seed"] == SEED
    assert list(doc["schemes"]) == ["msttr/multi-cbf", "ssttr/ecbf", "ssttr/multi-cbf"]
    for s in doc["schemes"].values():
        assert s["runs"] == N and s["failed_runs"] == 0
        assert 0.0 <= s["collision_rate"] <= 1.0 and 0.0 <= s["relaxed_rate"] <= 1.0
        assert set(s["min_clearance_m"]) >= {"p0", "p1", "p50"} and set(s["min_barrier"]) >= {"p0", "p50"}
        assert s["min_clearance_m"]["p0"] <= s["min_clearance_m"]["p1"] <= s["min_clearance_m"]["p50"]
        assert set(s["tracking_rmse_m"]) == {"tractor", "trailer"}
    sc = scenario_module.load("turn90")
    assert [(r["key"], r["low"], r["high"]) for r in doc["ranges"]] == [(c.key, c.low, c.high) for c in sc.campaign]
    t = doc["timing"]
    assert t["simulations"] == 3 * N and t["wall_s"] > 0 and t["simulations_per_s"] > 0
    assert doc["outputs"]["histograms"] == [
        "hist_min_clearance.png",
        "hist_min_barrier.png",
        "hist_tracking_rmse.png",
        "hist_progress.png",
    ]
    other = campaign.run_campaign("turn90", n=2, seed=SEED + 1, schemes=["ssttr/ecbf"], workers=1, show_progress=False)
    first = campaign.run_campaign("turn90", n=2, seed=SEED, schemes=["ssttr/ecbf"], workers=1, show_progress=False)
    assert other["schemes"]["ssttr/ecbf"]["min_clearance_m"] != first["schemes"]["ssttr/ecbf"]["min_clearance_m"]


def test_statistics_equal_an_independent_recomputation(serial):
    """Variation i is (seed, i)'s draw, loaded through scenario.load's own override path and simulated
    here; the campaign's numbers for the SSTTR ECBF must be exactly those of these runs."""
    _, doc = serial
    sc = scenario_module.load("turn90")
    ranges = [parse_vary(f"{c.key}={c.low!r}:{c.high!r}") for c in sc.campaign]
    mins, collided, relaxed, steps, barrier, lags, finished = [], [], 0, 0, [], [], []
    for i in range(N):
        run = simulate("turn90", scheme="ecbf", model="ssttr", overrides=overrides_of(SEED, i, ranges))
        mins.append(_min_clearance(run))
        collided.append(bool(np.any(run.clearance < 0)))
        relaxed += int(np.count_nonzero(run.relaxed))
        steps += len(run.control_t)
        cols = [j for j, name in enumerate(run.barrier_names) if ":obstacle[" in name]
        barrier.append(float(np.min(run.barrier[:, cols])))
        lags.append(float(np.linalg.norm(run.tractor_pose[-1, :2] - run.ref_tractor_pose[-1, :2])))
        # Finished: the tractor within 2 m (progress.finish_distance) of where the reference comes to rest.
        end = run.reference_path[-1]
        finished.append(bool(np.any(np.linalg.norm(run.tractor_pose[:, :2] - end, axis=1) <= 2.0)))
    s = doc["schemes"]["ssttr/ecbf"]
    assert s["collision_rate"] == sum(collided) / N
    assert s["struck_while_stopped"] == 0  # turn90's discs stand still: every contact is the vehicle's
    assert s["relaxed_rate"] == relaxed / steps
    assert s["min_clearance_m"]["p0"] == min(mins)
    assert s["min_clearance_m"]["p1"] == np.percentile(mins, 1)
    assert s["min_clearance_m"]["p50"] == np.percentile(mins, 50)
    assert s["min_barrier"]["p0"] == min(barrier)
    assert s["final_lag_m"]["max"] == pytest.approx(max(lags), rel=1e-12)  # hypot vs norm: last-bit
    assert s["not_finished_rate"] == (N - sum(finished)) / N
    worst = s["worst"]
    assert [w["variation"] for w in worst] == list(np.argsort(mins, kind="stable")[:3])
    assert [w["min_clearance_m"] for w in worst] == sorted(mins)[:3]


def test_a_written_worst_case_reproduces_its_run_exactly(serial):
    out, doc = serial
    for label, s in doc["schemes"].items():
        w = s["worst"][0]
        path = out / w["file"]
        sc = scenario_module.load(path)
        model, scheme = label.split("/")
        assert (scenario_module.model_name(sc), scenario_module.scheme_name(sc)) == (model, scheme)
        run = simulate(path)  # the file's own model and scheme
        assert _min_clearance(run) == w["min_clearance_m"]
        assert bool(np.any(run.clearance < 0)) == (w["collided"] or w["struck_while_stopped"])
        assert [o.x for o in sc.obstacles] == [w["values"]["obstacles[0].x"], w["values"]["obstacles[1].x"]]


def test_variation_streams_depend_only_on_seed_and_index():
    ranges = [parse_vary("obstacles.radius=0.8:1.2"), parse_vary("initial.psi=0.1:0.1")]
    children = np.random.SeedSequence(SEED).spawn(50)
    for i in (0, 1, 17, 49):
        a = variation_rng(SEED, i).random(4)
        b = np.random.default_rng(children[i]).random(4)
        assert np.array_equal(a, b)
    values = np.array([draw(SEED, i, ranges) for i in range(2000)])
    assert np.all((values[:, 0] >= 0.8) & (values[:, 0] < 1.2))
    assert np.all(values[:, 1] == 0.1)  # low == high: exactly that value
    assert abs(values[:, 0].mean() - 1.0) < 0.01  # uniform: mean 1.0, sd of the mean 0.0026
    assert len({tuple(v) for v in values}) == 2000
    assert draw(SEED, 3, ranges) != draw(SEED + 1, 3, ranges)


@pytest.mark.parametrize(
    "vary, named, problem",
    [
        ("obstacles[0].z=1:2", "obstacles[0].z", "not a numeric key"),
        ("reference.sped=3:5", "reference.sped", "did you mean"),
        ("obstacles[0].radius=-1:1", "obstacles[0].radius", "> 0"),
        ("obstacles[0].x=5:1", "obstacles[0].x", "LOW <= HIGH"),
        ("obstacles[7].x=1:2", "obstacles[7].x", "out of range"),
        ("reference.speed=3", "reference.speed", "LOW:HIGH"),
        ("reference.speed=a:b", "reference.speed", "numbers"),
        ("reference.speed=3:inf", "reference.speed", "finite"),
        ("reference.speed=3:30", "reference.speed", "v_max"),
        ("mpc.msttr.q=0:1", "mpc.msttr.q", "mpc.msttr.q[i]"),  # a list: one element at a time
        ("=1:2", "--vary", "KEY=LOW:HIGH"),
    ],
)
def test_bad_vary_is_a_clear_error_naming_the_key(vary, named, problem, tmp_path, capsys):
    code = cli.main(
        ["campaign", "turn90", "--n", "2", "--workers", "1", "--quiet", "--out", str(tmp_path), "--vary", vary]
    )
    err = capsys.readouterr().err
    assert code == 2
    assert named in err and problem in err, err
    assert not (tmp_path / "campaign.json").exists()


def test_nothing_to_vary_and_bad_schemes_are_refused(tmp_path, capsys):
    plain = tmp_path / "plain.toml"
    doc = scenario_module.read_document("turn90")
    del doc["campaign"]
    scenario_module.dump_document(plain, doc)
    assert cli.main(["campaign", str(plain), "--n", "2", "--workers", "1", "--quiet"]) == 2
    assert "nothing to vary" in capsys.readouterr().err
    with pytest.raises(ValueError, match="only for the SSTTR"):
        campaign.parse_scheme("msttr/ecbf", "msttr")
    with pytest.raises(ValueError, match="'mpc'"):
        campaign.parse_scheme("msttr/mpc", "msttr")
    assert campaign.parse_scheme("ecbf", "msttr") == ("ssttr", "ecbf")
    assert campaign.parse_scheme("none", "msttr") == ("msttr", "none")


def test_cli_writes_json_histograms_and_worst_cases(tmp_path, capsys):
    out, js = tmp_path / "out", tmp_path / "c.json"
    code = cli.main(
        [
            "campaign",
            "turn90",
            "--n",
            "3",
            "--seed",
            "3",
            "--scheme",
            "ssttr/ecbf",
            "--workers",
            "1",
            "--only-vary",
            "--vary",
            "obstacles[0].radius=1.8:2.2",
            "--vary",
            "obstacles[0].radius=1.9:2.1",
            "--worst",
            "2",
            "--json",
            str(js),
            "--out",
            str(out),
            "--quiet",
        ]
    )
    printed = capsys.readouterr().out
    assert code == 0
    doc = json.loads(js.read_text())
    assert doc["ranges"] == [{"key": "obstacles[0].radius", "low": 1.9, "high": 2.1, "from": "--vary"}]
    assert list(doc["schemes"]) == ["ssttr/ecbf"] and doc["n"] == 3 and doc["seed"] == 3
    for name in doc["outputs"]["histograms"]:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len(doc["outputs"]["worst_cases"]) == 2 and all((out / f).is_file() for f in doc["outputs"]["worst_cases"])
    assert "| ssttr/ecbf | 3 |" in printed and "simulations/s" in printed
    assert "| ssttr/ecbf | 3 |" in (out / "campaign.md").read_text()
    r = [w["values"]["obstacles[0].radius"] for w in doc["schemes"]["ssttr/ecbf"]["worst"]]
    assert all(1.9 <= v <= 2.1 for v in r) and not any(math.isnan(v) for v in r)
