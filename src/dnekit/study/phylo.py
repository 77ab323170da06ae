"""Comparative methods on taxon values and a tree: Pagel's lambda, Blomberg's K, PGLS under
Brownian motion and at the maximum-likelihood lambda, Garland et al.'s phylogenetic ANOVA
and Felsenstein's independent contrasts.

Every model is a generalized least-squares model through statsmodels' GLS. Pagel's lambda
scales the covariances between tips (not the variances), V(lambda) = lambda (V - D) + D,
D = diag(V); with C = D^-1/2 V D^-1/2 = Q diag(e) Q', the rotation W = Q' D^-1/2 turns
every V(lambda) into the diagonal lambda e + (1 - lambda), so that one eigendecomposition of
the tree serves every lambda the likelihood is asked at (the fit, its F test and its
likelihood are those of the tree's covariance: GLS is the same in any invertible basis,
and the likelihood is shifted by the rotation's log-determinant, added back).

Conventions (as phytools and nlme compute them, checked against them on a real tree):
lambda is searched on [0, maxLambda] (the tree's height over its deepest inner node's, 1
when the tree is not ultrametric), its likelihood-ratio test against lambda = 0 has one
degree of freedom; K's and the phylogenetic ANOVA's p-values are (1 + the number of
permuted or simulated statistics at least the observed) / (1 + their number).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .trees import Phylogeny

# ape's is.ultrametric tolerance: below it the tree's tips count as equidistant.
ULTRAMETRIC = np.sqrt(np.finfo(float).eps)
# A permuted or simulated statistic this close to the observed one (relatively) is a tie
# that reaches it: the same answer whatever the last bits of the two computations.
TIE = 1e-12


@dataclass(frozen=True)
class TreeModel:
    """A tree's Brownian covariance made ready for the methods: the rotation W and the
    eigenvalues e of its correlation matrix (see the module's docstring)."""

    phylogeny: Phylogeny
    covariance: np.ndarray
    rotation: np.ndarray
    eigenvalues: np.ndarray
    log_det_d: float
    max_lambda: float

    @classmethod
    def of(cls, phylogeny: Phylogeny) -> TreeModel:
        covariance = phylogeny.shared_path_lengths()
        d = np.diag(covariance).copy()
        scale = 1.0 / np.sqrt(d)
        eigenvalues, vectors = np.linalg.eigh(covariance * np.outer(scale, scale))
        return cls(
            phylogeny,
            covariance,
            vectors.T * scale[None, :],
            eigenvalues,
            float(np.sum(np.log(d))),
            _max_lambda(phylogeny),
        )

    @property
    def n(self) -> int:
        return self.phylogeny.n_tips

    def fit(self, y: np.ndarray, design: np.ndarray, lam: float = 1.0):
        """statsmodels' GLS of y on the design with the covariance V(lam), and its
        log-likelihood (maximum likelihood, as nlme's method="ML" and phytools give it)."""
        import statsmodels.api as sm

        sigma = lam * self.eigenvalues + (1.0 - lam)
        result = sm.GLS(self.rotation @ y, self.rotation @ design, sigma=sigma).fit()
        return result, float(result.llf - 0.5 * self.log_det_d)

    def best_lambda(
        self, y: np.ndarray, design: np.ndarray, most: float | None = None
    ) -> tuple[float, float]:
        """The lambda of largest likelihood in [0, most] (default maxLambda) and that
        likelihood (Brent's search, the interval's ends compared with its answer)."""
        from scipy.optimize import minimize_scalar

        def minus(lam):
            return -self.fit(y, design, lam)[1]

        most = self.max_lambda if most is None else min(most, self.max_lambda)
        upper = most * (1 - 1e-9)  # at maxLambda itself V may be singular
        found = minimize_scalar(minus, bounds=(0.0, upper), method="bounded",
                                options={"xatol": 1e-10})  # fmt: skip
        best = min([(minus(0.0), 0.0), (found.fun, float(found.x)), (minus(upper), upper)])
        return best[1], -best[0]


def _max_lambda(phylogeny: Phylogeny) -> float:
    """phytools' maxLambda: the tree's height over its deepest inner node's (ultrametric
    trees), else 1; a larger lambda would make the covariance of two tips exceed a
    variance."""
    if phylogeny.tip_depth_spread() > ULTRAMETRIC:
        return 1.0
    depth = phylogeny.depths()
    inner = depth[phylogeny.n_tips :]
    return float(depth[: phylogeny.n_tips].max() / inner.max()) if inner.max() > 0 else 1.0


def design_matrix(groups) -> tuple[np.ndarray, list[str]]:
    """Intercept and one column a group after the first (sorted): treatment coding."""
    levels = sorted(set(groups))
    columns = [np.ones(len(groups))]
    columns += [np.array([g == level for g in groups], dtype=float) for level in levels[1:]]
    return np.column_stack(columns), levels


def _f_test(result, k: int) -> tuple[float, float]:
    """F test that every group coefficient is 0 (the group term of nlme's anova)."""
    restriction = np.eye(result.params.shape[0])[1 : 1 + k]
    test = result.f_test(restriction)
    return float(np.squeeze(test.fvalue)), float(test.pvalue)


@dataclass(frozen=True)
class Lambda:
    value: float
    log_likelihood: float
    log_likelihood_at_0: float

    @property
    def p_value(self) -> float:
        from scipy.stats import chi2

        return float(chi2.sf(max(2 * (self.log_likelihood - self.log_likelihood_at_0), 0), 1))


def pagel_lambda(model: TreeModel, y: np.ndarray) -> Lambda:
    """Pagel's lambda of a trait by maximum likelihood (phytools' phylosig, method
    "lambda"), with the likelihood at lambda = 0 for the ratio test."""
    ones = np.ones((model.n, 1))
    value, log_likelihood = model.best_lambda(y, ones)
    return Lambda(value, log_likelihood, model.fit(y, ones, 0.0)[1])


def blomberg_k(
    model: TreeModel, y: np.ndarray, permutations: int, rng: np.random.Generator
) -> tuple[float, float]:
    """Blomberg's K (phylosig, method "K") and its permutation p-value: the observed
    ratio of the tips' variance about the phylogenetic mean to its Brownian expectation,
    against the same for the values shuffled over the tips."""
    n = model.n
    inverse_sum = model.fit(y, np.ones((n, 1)))[0].normalized_cov_params[0, 0]  # 1/sum(V^-1)
    expected = (np.trace(model.covariance) - n * inverse_sum) / (n - 1)
    shuffled = np.column_stack([y] + [rng.permutation(y) for _ in range(permutations)])
    # The GLS mean and residual form of every column at once (V^-1 = W' W, lambda = 1).
    white = model.rotation @ shuffled / np.sqrt(model.eigenvalues)[:, None]
    white_ones = model.rotation @ np.ones(n) / np.sqrt(model.eigenvalues)
    means = (white_ones @ white) * inverse_sum
    quadratic = (white * white).sum(axis=0) - means**2 / inverse_sum
    ratios = ((shuffled - means) ** 2).sum(axis=0) / quadratic / expected
    k = float(ratios[0])
    # A shuffle that gives the observed K (the values put back in place) reaches it, whatever
    # the rounding of the two computations.
    reaching = np.count_nonzero(ratios[1:] >= k * (1 - TIE))
    p = (1 + reaching) / (1 + permutations) if permutations else np.nan
    return k, float(p)


@dataclass(frozen=True)
class Pgls:
    f: float
    p: float
    log_likelihood: float
    lam: float


def pgls(model: TreeModel, y: np.ndarray, groups, lam: float | None = 1.0) -> Pgls:
    """PGLS of trait ~ group: at the given lambda (1: Brownian motion, nlme's corBrownian),
    or (lam None) at the lambda of largest likelihood of that model (corPagel by ML); the
    F test of the group term at it."""
    design, levels = design_matrix(groups)
    if lam is None:  # in [0, 1], as caper and nlme users bound it
        lam = model.best_lambda(y, design, most=1.0)[0]
    result, log_likelihood = model.fit(y, design, lam)
    f, p = _f_test(result, len(levels) - 1)
    return Pgls(f, p, log_likelihood, float(lam))


def one_way_anova(y: np.ndarray, groups) -> tuple[float, float]:
    """The ordinary one-way ANOVA's F and p (statsmodels' OLS), the taxa independent."""
    import statsmodels.api as sm

    design, levels = design_matrix(groups)
    return _f_test(sm.OLS(y, design).fit(), len(levels) - 1)


def _anova_f(values: np.ndarray, codes: np.ndarray, k: int) -> np.ndarray:
    """One-way ANOVA F of every column of `values` (taxa x columns) at once."""
    n = len(codes)
    counts = np.bincount(codes, minlength=k).astype(float)
    sums = np.zeros((k, values.shape[1]))
    np.add.at(sums, codes, values)
    means = sums / counts[:, None]
    grand = values.mean(axis=0)
    between = (counts[:, None] * (means - grand) ** 2).sum(axis=0)
    within = ((values - means[codes]) ** 2).sum(axis=0)
    return (between / (k - 1)) / (within / (n - k))


def brownian_tips(phylogeny: Phylogeny, simulations: int, rng: np.random.Generator) -> np.ndarray:
    """Trait values at the tips (taxa x simulations) by Brownian motion of unit rate from
    0 at the root (fastBM's model)."""
    values = np.zeros((len(phylogeny.parent), simulations))
    steps = rng.standard_normal((len(phylogeny.parent), simulations))
    steps *= np.sqrt(phylogeny.length)[:, None]
    for node in [*range(phylogeny.n_tips + 1, len(phylogeny.parent)), *range(phylogeny.n_tips)]:
        values[node] = values[phylogeny.parent[node]] + steps[node]
    return values[: phylogeny.n_tips]


def phylogenetic_anova(
    phylogeny: Phylogeny, y: np.ndarray, groups, simulations: int, rng: np.random.Generator
) -> float:
    """Garland et al.'s (1993) phylogenetic ANOVA (phytools' phylANOVA): the p-value of the
    ordinary F among traits simulated by Brownian motion on the tree (F does not depend on
    the rate or the root's value, so neither is estimated)."""
    if not simulations:
        return float("nan")
    levels = sorted(set(groups))
    codes = np.array([levels.index(g) for g in groups])
    observed = _anova_f(y[:, None], codes, len(levels))[0]
    null = _anova_f(brownian_tips(phylogeny, simulations, rng), codes, len(levels))
    return float((1 + np.count_nonzero(null >= observed * (1 - TIE))) / (1 + simulations))


def independent_contrasts(phylogeny: Phylogeny, y: np.ndarray) -> np.ndarray:
    """Felsenstein's (1985) standardized independent contrasts (ape's pic), one an inner
    node in the tree's order; a node of more than two children is read as resolved into
    pairs, its first two children first, by branches of length 0 (multi2di)."""
    kids = phylogeny.children()
    value = np.zeros(len(phylogeny.parent))
    value[: phylogeny.n_tips] = y
    extra = np.zeros(len(phylogeny.parent))  # each node's branch's lengthening
    contrasts = []
    for node in range(len(phylogeny.parent) - 1, phylogeny.n_tips - 1, -1):
        first, *rest = kids[node]
        x, v = value[first], phylogeny.length[first] + extra[first]
        for other in rest:
            x2, v2 = value[other], phylogeny.length[other] + extra[other]
            contrasts.append((node, (x - x2) / np.sqrt(v + v2)))
            x, v = (x / v + x2 / v2) / (1 / v + 1 / v2), v * v2 / (v + v2)
        value[node], extra[node] = x, v
    return np.array([c for _, c in sorted(contrasts, key=lambda item: item[0])])


@dataclass(frozen=True)
class ContrastFit:
    slope: float
    r: float
    t: float
    p: float
    n_contrasts: int


def contrast_regression(phylogeny: Phylogeny, x: np.ndarray, y: np.ndarray) -> ContrastFit:
    """The regression through the origin of y's contrasts on x's (statsmodels' OLS), the
    way two traits are compared with independent contrasts."""
    return contrasts_regression(
        independent_contrasts(phylogeny, x), independent_contrasts(phylogeny, y)
    )


def contrasts_regression(cx: np.ndarray, cy: np.ndarray) -> ContrastFit:
    """`contrast_regression` of contrasts already computed."""
    import statsmodels.api as sm

    result = sm.OLS(cy, cx[:, None]).fit()
    r = float(cx @ cy / np.sqrt((cx @ cx) * (cy @ cy)))
    return ContrastFit(
        float(result.params[0]), r, float(result.tvalues[0]), float(result.pvalues[0]), len(cx)
    )
