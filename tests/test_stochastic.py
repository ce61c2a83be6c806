"""Deviation-aware choice (plev_cli/evaluator/choice/stochastic.py): closed forms, Monte-Carlo, the warm-dish case (ch. 8)."""

import math
from statistics import NormalDist

import pytest

from plev_cli.evaluator.choice.metrics import MetricError, ThesisMetric, parse_metric
from plev_cli.evaluator.choice.stochastic import MaxOfNormals, MonteCarlo, Normal, closed_form, exact_quantile, score
from plev_cli.evaluator.choice.stochastic import best as choose
from plev_cli.evaluator.parallel.schedule import Par, Seq

Z95 = NormalDist().inv_cdf(0.95)  # 1.6448536…
PHI = NormalDist().cdf


def test_parse_metric():
    assert parse_metric("quantile:0.95").value == 0.95
    assert parse_metric("deadline:50").kind == "deadline"
    assert parse_metric("parallel") is ThesisMetric.PARALLEL
    for bad, col in (("quantile:1.5", 10), ("quantile:", 10), ("deadline:-3", 10), ("quantile:abc", 10)):
        with pytest.raises(MetricError) as e:
            parse_metric(bad)
        assert str(e.value).startswith(f"--metric:1:{col}: ")


def test_a_sequence_of_normals_is_normal():
    # N(35, 3) then N(10, 4): N(45, √(9 + 16) = 5)
    d = closed_form(Seq((0, 1)), [Normal(35, 3), Normal(10, 4)])
    assert d == Normal(45, 5)
    assert exact_quantile(d, 0.95) == pytest.approx(45 + Z95 * 5, abs=1e-9)


def test_a_parallel_block_of_normals_has_the_product_cdf():
    d = closed_form(Par((0, 1)), [Normal(0, 1), Normal(0, 1)])
    assert isinstance(d, MaxOfNormals)
    # P(max ≤ t) = Φ(t)² = ½ ⇔ t = Φ⁻¹(√½)
    assert exact_quantile(d, 0.5) == pytest.approx(NormalDist().inv_cdf(math.sqrt(0.5)), abs=1e-9)


def test_a_constant_before_a_parallel_block_stays_exact():
    d = closed_form(Seq((0, Par((1, 2)))), [Normal(10, 0), Normal(5, 1), Normal(6, 2)])
    assert isinstance(d, MaxOfNormals) and d.shift == 10
    s = score(parse_metric("deadline:16"), Seq((0, Par((1, 2)))), [Normal(10, 0), Normal(5, 1), Normal(6, 2)])
    assert s.method == "exact" and s.value == pytest.approx(PHI(1) * PHI(0), abs=1e-12)


def _numeric_cdf(t: float) -> float:
    """P(X + max(Y1, Y2) ≤ t), X ~ N(10, 2), Yi ~ N(5, 1): ∫ φ_X(x) Φ(t − x − 5)² dx by the midpoint rule."""
    xs = [10 - 12 + 24 * (k + 0.5) / 20000 for k in range(20000)]
    dx = 24 / 20000
    nx = NormalDist(10, 2)
    return math.fsum(nx.pdf(x) * PHI(t - x - 5) ** 2 for x in xs) * dx


def test_monte_carlo_where_there_is_no_closed_form():
    schedule, normals = Seq((0, Par((1, 2)))), [Normal(10, 2), Normal(5, 1), Normal(5, 1)]
    assert closed_form(schedule, normals) is None
    s = score(parse_metric("deadline:16"), schedule, normals, MonteCarlo(samples=40_000, seed=7))
    assert s.method == "monte-carlo" and s.samples == 40_000
    p = _numeric_cdf(16)
    assert s.stderr == pytest.approx(math.sqrt(p * (1 - p) / 40_000), rel=0.05)
    assert abs(s.value - p) < 4 * s.stderr
    again = score(parse_metric("deadline:16"), schedule, normals, MonteCarlo(samples=40_000, seed=7))
    assert again == s  # seeded: reproducible


def test_monte_carlo_quantile_has_an_error():
    schedule, normals = Seq((0, Par((1, 2)))), [Normal(10, 2), Normal(5, 1), Normal(5, 1)]
    s = score(parse_metric("quantile:0.9"), schedule, normals, MonteCarlo(samples=40_000, seed=1))
    assert s.stderr > 0
    # the quantile from the numeric CDF: P(T ≤ s.value) should be 0.9 within a few errors
    lo, hi = _numeric_cdf(s.value - 4 * s.stderr), _numeric_cdf(s.value + 4 * s.stderr)
    assert lo < 0.9 < hi


def test_warm_dish_choice():
    # ch. 8: a 45 s plan with 5 s deviation against a 40 s plan with 25 s.
    careful, rushed = Seq((0, 1)), Seq((0, 1))
    careful_n = [Normal(35, 3), Normal(10, 4)]   # 45 ± 5
    rushed_n = [Normal(30, 24), Normal(10, 7)]   # 40 ± √(576 + 49) = 25
    for metric, want in (("quantile:0.95", 0), ("deadline:50", 0)):
        m = parse_metric(metric)
        scores = [(0, score(m, careful, careful_n)), (1, score(m, rushed, rushed_n))]
        assert choose(scores, m) == want
    m = parse_metric("deadline:50")
    # P(N(45, 5) ≤ 50) = Φ(1) ≈ 0.841;  P(N(40, 25) ≤ 50) = Φ(0.4) ≈ 0.655
    assert score(m, careful, careful_n).value == pytest.approx(PHI(1), abs=1e-12)
    assert score(m, rushed, rushed_n).value == pytest.approx(PHI(0.4), abs=1e-12)
    # 95 % quantiles: 45 + 1.645·5 ≈ 53.2 s against 40 + 1.645·25 ≈ 81.1 s
    q = parse_metric("quantile:0.95")
    assert score(q, rushed, rushed_n).value == pytest.approx(40 + Z95 * 25, abs=1e-9)


def test_zero_std_is_a_step():
    assert score(parse_metric("deadline:5"), Seq((0,)), [Normal(5, 0)]).value == 1.0
    assert score(parse_metric("deadline:4.9"), Par((0, 1)), [Normal(5, 0), Normal(1, 0)]).value == 0.0


# --------------------------------------------------------------------------- through the CLI
DATA = __import__("pathlib").Path(__file__).parent / "data"
WARM = ["--domain", str(DATA / "warm_dish.lisp"), "--problem", str(DATA / "warm_dish.lisp"),
        "--durations", str(DATA / "warm_dish.csv")]


def gantt_json(*args):
    import json

    from click.testing import CliRunner

    from plev_cli.cli import main
    r = CliRunner().invoke(main, ["gantt", *WARM, *args, "--format", "json"])
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    bars = doc["charts"][0]["bars"]
    first_lane = bars[0]["lane"]  # an action appears in every lane it holds; one lane lists each once
    return doc, [b["label"] for b in bars if b["lane"] == first_lane and not b["measured"]]


@pytest.mark.parametrize("args", [["--metric", "quantile:0.95"], ["--deadline", "50"], ["--metric", "deadline:50"]])
def test_warm_dish_deviation_aware_metrics_pick_the_careful_plan(args):
    doc, labels = gantt_json(*args)
    assert labels == ["CARRY_DISH_CAREFULLY TABLE1", "PLACE_DISH_GENTLY TABLE1"]  # 45 ± 5
    assert doc["charts"][0]["score"]["method"] == "exact"  # a sequence of normals


def test_warm_dish_mean_parallel_picks_the_rushed_plan():
    _, labels = gantt_json("--metric", "parallel")
    assert labels == ["RUSH_DISH TABLE1", "PLACE_DISH_QUICKLY TABLE1"]  # 40 ± 25


def test_warm_dish_text_shows_scores():
    from click.testing import CliRunner

    from plev_cli.cli import main
    r = CliRunner().invoke(main, ["gantt", *WARM, "--deadline", "50"])
    assert r.exit_code == 0, r.output
    # P(N(45, 5) ≤ 50) = Φ(1) = 0.8413, P(N(40, 25) ≤ 50) = Φ(0.4) = 0.6554
    assert "0.8413" in r.output and "0.6554" in r.output and "← chosen" in r.output
    bad = CliRunner().invoke(main, ["gantt", *WARM, "--metric", "quantile:2"])
    assert bad.exit_code == 2 and bad.output.startswith("plev: error: --metric: quantile level 2 ")


def test_monte_carlo_through_the_cli_is_seeded_and_reports_its_error(tmp_path):
    import json

    from click.testing import CliRunner

    from plev_cli import paths
    from plev_cli.cli import main
    # the thesis's means with a 1 s std everywhere: plan B of attend table 4 is ( BLIND ( [DOWN TUCK] FAST ) ),
    # a normal plus a maximum — no closed form
    lines = paths.DEFAULT_DURATIONS.read_text().splitlines()
    rows = [lines[0]] + [line.rsplit(",", 2)[0] + ",1,10" for line in lines[1:]]
    csv = tmp_path / "std1.csv"
    csv.write_text("\n".join(rows) + "\n")
    args = ["gantt", "--problem", "attend_table4", "--durations", str(csv), "--metric", "quantile:0.9",
            "--plans", "2", "--samples", "20000", "--format", "json"]
    runs = [CliRunner().invoke(main, args + ["--seed", str(s)]) for s in (3, 3, 4)]
    assert all(r.exit_code == 0 for r in runs), runs[0].output
    scores = [json.loads(r.stdout)["charts"][0]["score"] for r in runs]
    assert scores[0]["method"] == "monte-carlo" and scores[0]["samples"] == 20000 and scores[0]["stderr"] > 0
    assert scores[0] == scores[1] and scores[0]["value"] != scores[2]["value"]
    # two seeds agree within a few standard errors
    assert abs(scores[0]["value"] - scores[2]["value"]) < 6 * scores[0]["stderr"]


# --------------------------------------------------------------------------- through plev evaluate and plev plan


def evaluate_json(*args, command="evaluate"):
    import json

    from click.testing import CliRunner

    from plev_cli.cli import main
    r = CliRunner().invoke(main, [command, *WARM, *args, "--format", "json"])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


def _ops(doc, number):
    """The operators of the plan numbered ``number`` (JSON names plans by number, from 1)."""
    return [a["op"] for a in next(p for p in doc["plans"] if p["plan"] == number)["actions"]]


CAREFUL = ["!CARRY_DISH_CAREFULLY", "!PLACE_DISH_GENTLY"]  # 45 ± 5
RUSHED = ["!RUSH_DISH", "!PLACE_DISH_QUICKLY"]  # 40 ± 25


@pytest.mark.parametrize("args, key", [(["--metric", "quantile:0.95"], "quantile:0.95"),
                                       (["--deadline", "50"], "deadline:50"),
                                       (["--metric", "deadline:50"], "deadline:50")])
def test_evaluate_deviation_aware_metrics_pick_the_careful_plan(args, key):
    doc = evaluate_json(*args)
    assert doc["metric"] == key
    assert _ops(doc, doc["best"][key]) == CAREFUL
    # the three metrics' choices stay where they were: M2 and M3 take the rushed plan (40 s < 45 s)
    assert {"steps", "sequential", "parallel"} <= set(doc["best"])
    assert _ops(doc, doc["best"]["parallel"]) == RUSHED
    scores = {s["plan"]: s for s in doc["stochastic"]["scores"]}
    careful = doc["best"][key]
    assert scores[careful]["method"] == "exact" and scores[careful]["samples"] == 0
    if key.startswith("deadline"):
        assert scores[careful]["value"] == pytest.approx(PHI(1), abs=1e-12)  # P(N(45, 5) ≤ 50)
    else:
        assert scores[careful]["value"] == pytest.approx(45 + Z95 * 5, abs=1e-9)  # 53.2 s
    # saves against M1's choice: M1 (2 steps each, a tie) takes the earlier plan, the careful one
    assert doc["savings"][key] == {"sequential": 0.0, "parallel": 0.0}


def test_evaluate_mean_parallel_picks_the_rushed_plan():
    doc = evaluate_json("--metric", "parallel")
    assert doc["metric"] == "parallel" and _ops(doc, doc["best"]["parallel"]) == RUSHED
    assert "stochastic" not in doc and set(doc["best"]) == {"steps", "sequential", "parallel"}


def test_evaluate_text_lists_the_choice_with_its_method_and_the_metric_beside_m1_m3():
    from click.testing import CliRunner

    from plev_cli.cli import main
    r = CliRunner().invoke(main, ["evaluate", *WARM, "--deadline", "50"])
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    assert lines[0] == "deadline:50 chooses plan #1 of 2 (exact, closed form):"
    assert lines[1] == "Plan #1 with 45.0 (45.0) cost and 2 steps:"
    assert "-!CARRY_DISH_CAREFULLY TABLE1- 35" in r.stdout
    # the choices table: a deadline:50 column beside M1–M3 and a row for its own choice
    rows = {line.split()[0] + " " + line.split()[1]: line.split() for line in lines
            if line.strip().startswith(("M1 ", "M2 ", "M3 ", "deadline:50 "))}
    assert rows["M3 parallel"][2:7] == ["#2", "2", "40.0", "40.0", "0.6554"]  # Φ(0.4)
    assert rows["deadline:50 #1"][1:6] == ["#1", "2", "45.0", "45.0", "0.8413"]  # Φ(1)


def test_evaluate_monte_carlo_is_seeded_and_printed(tmp_path):
    import json

    from click.testing import CliRunner

    from plev_cli import paths
    from plev_cli.cli import main
    lines = paths.DEFAULT_DURATIONS.read_text().splitlines()
    csv = tmp_path / "std1.csv"  # the thesis's means, 1 s std everywhere: plan B has no closed form
    csv.write_text("\n".join([lines[0]] + [line.rsplit(",", 2)[0] + ",1,10" for line in lines[1:]]) + "\n")
    args = ["evaluate", "--problem", "attend_table4", "--durations", str(csv), "--metric", "quantile:0.9",
            "--samples", "20000", "--seed", "5"]
    docs = [json.loads(CliRunner().invoke(main, args + ["--format", "json"]).stdout) for _ in range(2)]
    assert docs[0] == docs[1]  # seeded
    scores = {s["plan"]: s for s in docs[0]["stochastic"]["scores"]}
    # B = ( BLIND ( [DOWN TUCK] FAST ) ): a normal plus a maximum → sampled; A is a plain sequence → exact
    assert scores[2]["method"] == "monte-carlo" and scores[2]["samples"] == 20000 and scores[2]["stderr"] > 0
    assert scores[1]["method"] == "exact"
    text = CliRunner().invoke(main, args).stdout
    chosen = docs[0]["best"]["quantile:0.9"]
    s = scores[chosen]
    how = "exact, closed form" if s["method"] == "exact" else \
        f"Monte-Carlo, 20000 samples, std. error {s['stderr']:.4f} s"
    assert text.splitlines()[0] == f"quantile:0.9 chooses plan #{chosen} of 3 ({how}):"


def test_plan_scores_every_plan_by_a_deviation_aware_metric():
    doc = evaluate_json("--metric", "quantile:0.95", command="plan")
    assert _ops(doc, doc["best"]["quantile:0.95"]) == CAREFUL and "metric" not in doc
    assert len(doc["stochastic"]["scores"]) == 2
    from click.testing import CliRunner

    from plev_cli.cli import main
    r = CliRunner().invoke(main, ["plan", *WARM, "--metric", "quantile:0.95"])
    assert r.exit_code == 0 and "quantile:0.95" in r.stdout and "81.12" in r.stdout  # 40 + 1.645·25
    bad = CliRunner().invoke(main, ["plan", *WARM, "--metric", "fastest"])
    assert bad.exit_code == 2 and bad.stderr.startswith("plev: error: --metric: ")
