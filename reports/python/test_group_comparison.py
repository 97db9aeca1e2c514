"""The fit's group comparison (groups.csv) against an independent implementation.

`lockbox fit --per-subject` of the synthetic robot-box data (data/synthetic/) writes fits.csv
and groups.csv. Here each subject's log evidence is read back from fits.csv (−BIC/2), and
random-effects Bayesian model selection (Stephan et al. 2009; Rigoux et al. 2014) is computed
again with numpy and scipy, written from the papers' equations without the engine's code:

- the variational Dirichlet α, its expected frequencies and the frequencies' 95 % intervals
  (`scipy.stats.beta.ppf` of the Beta marginals);
- the free energy, the null model's evidence and the Bayesian omnibus risk;
- exceedance probabilities by sampling the Dirichlet (numpy's generator, 10⁶ draws: the engine
  integrates them exactly, so they agree to the sampling error) or, for two families, by
  `scipy.stats.beta.sf`;
- families as the log of the mean of their members' evidences, for every partition listed.

Run by .ci/run: `LOCKBOX=target/release/lockbox python -m pytest reports/python`.
"""

import os
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import special, stats

REPO = Path(__file__).resolve().parents[2]
LOCKBOX = os.environ.get("LOCKBOX", str(REPO / "target" / "release" / "lockbox"))
CI_OUT = os.environ.get("LOCKBOX_CI_OUT")
DRAWS = 1_000_000


@pytest.fixture(scope="module")
def fit_folder(tmp_path_factory):
    """The synthetic fit's folder: CI's out/ci-fit when it is there, else a fresh fit."""
    if CI_OUT and (Path(CI_OUT) / "ci-fit" / "groups.csv").is_file():
        return Path(CI_OUT) / "ci-fit"
    out = tmp_path_factory.mktemp("group") / "fit"
    done = subprocess.run(
        [
            LOCKBOX, "fit", "data/synthetic/robot-maxce-uniform.csv",
            "--lockbox", "lockboxes/robot.toml",
            "--candidates", "data/synthetic/candidates.toml", "--per-subject",
            "--out", str(out),
        ],
        cwd=REPO, capture_output=True, text=True,
    )
    assert done.returncode == 0, done.stderr
    return out


def rfx(lme):
    """Variational random-effects BMS of a subjects × models table of log evidences."""
    n, k = lme.shape
    a0 = np.ones(k)
    a = a0.copy()
    for _ in range(10_000):
        u = lme + special.digamma(a)
        g = np.exp(u - special.logsumexp(u, axis=1, keepdims=True))
        new = a0 + g.sum(axis=0)
        done = np.max(np.abs(new - a)) < 1e-10
        a = new
        if done:
            break
    u = lme + special.digamma(a)
    g = np.exp(u - special.logsumexp(u, axis=1, keepdims=True))
    e_ln_r = special.digamma(a) - special.digamma(a.sum())
    f1 = (
        special.gammaln(a0.sum()) - special.gammaln(a0).sum() + ((a0 - 1) * e_ln_r).sum()
        + (g * (lme + e_ln_r - np.log(np.where(g > 0, g, 1)))).sum()
        + special.gammaln(a).sum() - special.gammaln(a.sum()) - ((a - 1) * e_ln_r).sum()
    )
    f0 = (special.logsumexp(lme, axis=1) - np.log(k)).sum()
    bor = 1 / (1 + np.exp(f1 - f0))
    if k == 2:
        xp = np.array([stats.beta.sf(0.5, a[0], a[1]), stats.beta.sf(0.5, a[1], a[0])])
    else:
        r = np.random.default_rng(1).dirichlet(a, size=DRAWS)
        xp = np.bincount(r.argmax(axis=1), minlength=k) / DRAWS
    return {
        "alpha": a,
        "frequency": a / a.sum(),
        "frequency_low": stats.beta.ppf(0.025, a, a.sum() - a),
        "frequency_high": stats.beta.ppf(0.975, a, a.sum() - a),
        "exceedance": xp,
        "bor": np.full(k, bor),
        "protected_exceedance": (1 - bor) * xp + bor / k,
    }


def test_groups_csv_matches_an_independent_implementation(fit_folder):
    fits = pd.read_csv(fit_folder / "fits.csv")
    groups = pd.read_csv(fit_folder / "groups.csv")
    subjects = fits[fits["scope"] == "subject"]
    lme = subjects.pivot(index="subject", columns="candidate", values="bic") / -2
    assert set(groups["evidence"]) == {"bic"}
    assert (groups["subjects"] == len(lme)).all()
    partitions = list(dict.fromkeys(groups["partition"]))
    assert partitions[:3] == ["candidates", "strategy", "prior"]
    for partition in partitions:
        rows = groups[groups["partition"] == partition]
        families = [m.split(";") for m in rows["members"]]
        table = np.column_stack([
            special.logsumexp(lme[members].to_numpy(), axis=1) - np.log(len(members))
            for members in families
        ])
        ours = rfx(table)
        for column in ["alpha", "frequency", "frequency_low", "frequency_high", "bor"]:
            np.testing.assert_allclose(
                rows[column], ours[column], rtol=1e-6, atol=1e-9, err_msg=f"{partition} {column}"
            )
        # Sampling error of 10⁶ draws: at most 0.0005 (s.d.); exact for two families.
        tolerance = 1e-6 if len(rows) == 2 else 0.003
        for column in ["exceedance", "protected_exceedance"]:
            np.testing.assert_allclose(
                rows[column], ours[column], atol=tolerance, err_msg=f"{partition} {column}"
            )
        assert abs(rows["exceedance"].sum() - 1) < 1e-8
