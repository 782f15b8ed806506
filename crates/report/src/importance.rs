//! Hyperparameter importances by fANOVA over a random forest (Hutter et al. 2014, "An
//! Efficient Approach for Assessing Hyperparameter Importance"), computed as Optuna's
//! `FanovaImportanceEvaluator` does.
//!
//! **What it computes.** A random forest regressor is fitted to the fitness of the evaluated
//! points. Each tree is a piecewise-constant function on the unit hypercube `[0, 1]^d`: a
//! leaf is a box bounded by the tree's splits. For each tree, its variance over the uniform
//! measure on the cube is `V = Σ vol(leaf)·(value − mean)²`, and the main effect of
//! parameter `j` is the marginal `f_j(x_j)` (the tree averaged over all the other
//! parameters), whose variance is `V_j`. The tree's share for `j` is `V_j / V`; trees with
//! `V = 0` are skipped. A parameter's importance is the mean share over the trees, its
//! `std` the (population) standard deviation over the trees; the means are then normalised
//! to sum to 1 and the `std`s scaled by the same factor.
//!
//! **Main effects only.** Interactions (`V_{jk}` and higher) are not reported; the shares
//! are of the main effects' total, not of the whole variance, so a fitness driven by an
//! interaction still shows shares summing to 1. With few points (e.g. 50 evaluations) the
//! forest is a coarse fit and the shares are rough; `std` says how much the trees disagree,
//! not how much another tune would differ.
//!
//! **The forest** ([`ForestConfig`]): 64 trees, each grown on a bootstrap sample (`n` draws
//! with replacement) by CART splits that minimise the sum of squared errors, thresholds at
//! midpoints between consecutive distinct values, every feature considered at each node,
//! depth at most 64, a node split when it has at least 2 samples and each side keeps at
//! least 1; leaves hold the mean fitness.
//!
//! **Against Optuna.** `FanovaImportanceEvaluator(n_trees=64, max_depth=64, seed=None)`
//! fits scikit-learn's `RandomForestRegressor(n_estimators=n_trees, max_depth=max_depth,
//! min_samples_split=2, min_samples_leaf=1, random_state=seed)`, leaving scikit-learn's
//! defaults for the rest: squared-error criterion, `max_features=1.0` (all features),
//! `bootstrap=True` with `n` draws, no minimum impurity decrease. Our defaults are the
//! same. Where we differ: the random numbers (ChaCha8 from a `u64`, not NumPy's), so the
//! numbers match Optuna's in distribution, not digit for digit; Optuna integrates over each
//! parameter's range in its own units (`transform_log=False`: a log-scaled range is
//! integrated linearly), here over `[0, 1]` as the caller mapped it (a log-scaled range
//! mapped in log space weighs each decade equally); Optuna returns only the normalised
//! means, we also return the scaled `std`; Optuna raises when every tree is constant, we
//! return [`ImportanceError::NoVariance`]. A parameter whose values are all equal is never
//! split on and gets 0, as Optuna gives a single-valued distribution 0.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One parameter's share of the fitness variance.
#[derive(Debug, Clone, PartialEq)]
pub struct Importance {
    /// The parameter's name, as given in `keys`.
    pub key: String,
    /// Its share of the main effects' variance: a fraction, all of them summing to 1.
    pub importance: f64,
    /// The standard deviation of that share over the forest's trees (same normalisation).
    pub std: f64,
}

/// Why importances could not be computed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ImportanceError {
    /// `keys` is empty.
    #[error("no parameters: importances need at least one key")]
    NoParameters,
    /// A key appears twice in `keys`.
    #[error("parameter {0:?} is listed twice in the keys")]
    DuplicateKey(String),
    /// `points` and `fitness` have different lengths.
    #[error("{points} points but {fitness} fitness values: one fitness per point")]
    FitnessCount {
        /// The number of points.
        points: usize,
        /// The number of fitness values.
        fitness: usize,
    },
    /// A row's length is not the number of keys.
    #[error("point {row} has {len} values but there are {keys} keys: one value per key")]
    RowLength {
        /// The row's index.
        row: usize,
        /// Its number of values.
        len: usize,
        /// The number of keys.
        keys: usize,
    },
    /// A parameter value is NaN, infinite or outside `[0, 1]`.
    #[error(
        "point {row}'s value for {key:?} is {value}: values must be finite and in [0, 1] (map \
         each parameter's range onto [0, 1] first)"
    )]
    BadValue {
        /// The row's index.
        row: usize,
        /// The parameter.
        key: String,
        /// The value.
        value: f64,
    },
    /// A fitness value is NaN or infinite.
    #[error("fitness {row} is {value}: fitness must be finite")]
    NonFiniteFitness {
        /// The row's index.
        row: usize,
        /// The value.
        value: f64,
    },
    /// Fewer than 4 points, or fewer than 2 distinct fitness values.
    #[error(
        "{points} points with {distinct} distinct fitness values: importances need at least \
         4 points and 2 distinct fitness values"
    )]
    TooFewPoints {
        /// The number of points.
        points: usize,
        /// The number of distinct fitness values.
        distinct: usize,
    },
    /// The fitted forest's main effects have no variance.
    #[error(
        "the fitted forest's main effects have no variance (every tree is constant, or varies \
         only through interactions): there is no share to report"
    )]
    NoVariance,
    /// A [`ForestConfig`] setting is out of range.
    #[error("invalid forest setting: {0}")]
    BadConfig(String),
}

/// The random forest's settings; [`Default`] is Optuna's (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct ForestConfig {
    /// The number of trees (default 64).
    pub trees: usize,
    /// The maximum depth of a tree, the root at depth 0 (default 64).
    pub max_depth: usize,
    /// A node with fewer samples is a leaf (default 2; at least 2).
    pub min_samples_split: usize,
    /// Each side of a split keeps at least this many samples (default 1; at least 1).
    pub min_samples_leaf: usize,
    /// The fraction of the features drawn at each node, in (0, 1]; at least one is drawn
    /// (`max(1, ⌊fraction·d⌋)`, as scikit-learn). Default 1.0: all features.
    pub max_features: f64,
}

impl Default for ForestConfig {
    fn default() -> Self {
        ForestConfig {
            trees: 64,
            max_depth: 64,
            min_samples_split: 2,
            min_samples_leaf: 1,
            max_features: 1.0,
        }
    }
}

/// `keys`: the parameter names; `points`: one row per evaluation, values already mapped to
/// [0, 1] per parameter by the caller (e.g. a log-scaled range mapped in log space);
/// `fitness`: one per row. `seed`: the forest's RNG. Returns one Importance per key, in the
/// order of `keys` (the caller sorts if it wants). Uses [`ForestConfig::default`].
pub fn importances(
    keys: &[String],
    points: &[Vec<f64>],
    fitness: &[f64],
    seed: u64,
) -> Result<Vec<Importance>, ImportanceError> {
    importances_with(keys, points, fitness, &ForestConfig::default(), seed)
}

/// [`importances`] with the forest's settings given.
pub fn importances_with(
    keys: &[String],
    points: &[Vec<f64>],
    fitness: &[f64],
    config: &ForestConfig,
    seed: u64,
) -> Result<Vec<Importance>, ImportanceError> {
    validate(keys, points, fitness, config)?;
    let d = keys.len();
    // sklearn's rule: max(1, int(fraction · d)).
    let per_node = ((config.max_features * d as f64) as usize).clamp(1, d);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut shares: Vec<Vec<f64>> = vec![Vec::with_capacity(config.trees); d];
    for _ in 0..config.trees {
        let tree = grow_tree(points, fitness, config, per_node, &mut rng);
        if let Some(fractions) = tree_fractions(&tree, d) {
            for (share, f) in shares.iter_mut().zip(fractions) {
                share.push(f);
            }
        }
    }
    if shares[0].is_empty() {
        return Err(ImportanceError::NoVariance);
    }
    let stats: Vec<(f64, f64)> = shares.iter().map(|s| mean_std(s)).collect();
    let total: f64 = stats.iter().map(|s| s.0).sum();
    if total <= 0.0 || !total.is_finite() {
        return Err(ImportanceError::NoVariance);
    }
    Ok(keys
        .iter()
        .zip(stats)
        .map(|(key, (mean, std))| Importance {
            key: key.clone(),
            importance: mean / total,
            std: std / total,
        })
        .collect())
}

fn validate(
    keys: &[String],
    points: &[Vec<f64>],
    fitness: &[f64],
    config: &ForestConfig,
) -> Result<(), ImportanceError> {
    let c = config;
    for (bad, what) in [
        (c.trees == 0, "trees must be at least 1"),
        (
            c.max_depth == 0,
            "max_depth must be at least 1 (depth 0 is a constant tree)",
        ),
        (
            c.min_samples_split < 2,
            "min_samples_split must be at least 2",
        ),
        (
            c.min_samples_leaf < 1,
            "min_samples_leaf must be at least 1",
        ),
        (
            !(c.max_features > 0.0 && c.max_features <= 1.0),
            "max_features must be in (0, 1]",
        ),
    ] {
        if bad {
            return Err(ImportanceError::BadConfig(what.to_string()));
        }
    }
    if keys.is_empty() {
        return Err(ImportanceError::NoParameters);
    }
    for (i, key) in keys.iter().enumerate() {
        if keys[..i].contains(key) {
            return Err(ImportanceError::DuplicateKey(key.clone()));
        }
    }
    if points.len() != fitness.len() {
        return Err(ImportanceError::FitnessCount {
            points: points.len(),
            fitness: fitness.len(),
        });
    }
    for (row, point) in points.iter().enumerate() {
        if point.len() != keys.len() {
            return Err(ImportanceError::RowLength {
                row,
                len: point.len(),
                keys: keys.len(),
            });
        }
        if let Some((&value, key)) = point
            .iter()
            .zip(keys)
            .find(|(v, _)| !(0.0..=1.0).contains(*v))
        {
            let key = key.clone();
            return Err(ImportanceError::BadValue { row, key, value });
        }
    }
    if let Some((row, &value)) = fitness.iter().enumerate().find(|(_, f)| !f.is_finite()) {
        return Err(ImportanceError::NonFiniteFitness { row, value });
    }
    let mut sorted = fitness.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted.dedup();
    if points.len() < 4 || sorted.len() < 2 {
        return Err(ImportanceError::TooFewPoints {
            points: points.len(),
            distinct: sorted.len(),
        });
    }
    Ok(())
}

/// Mean and population standard deviation (NumPy's `std`, as Optuna uses).
fn mean_std(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

#[derive(Debug, Clone, PartialEq)]
enum Node {
    Leaf(f64),
    /// `x[feature] <= threshold` goes to `left`.
    Split {
        feature: usize,
        threshold: f64,
        left: usize,
        right: usize,
    },
}

/// A regression tree; the root is `nodes[0]`.
#[derive(Debug, Clone, PartialEq)]
struct Tree {
    nodes: Vec<Node>,
}

struct Grower<'a> {
    points: &'a [Vec<f64>],
    fitness: &'a [f64],
    config: &'a ForestConfig,
    per_node: usize,
    rng: &'a mut ChaCha8Rng,
    nodes: Vec<Node>,
    features: Vec<usize>,
    order: Vec<usize>,
}

fn grow_tree(
    points: &[Vec<f64>],
    fitness: &[f64],
    config: &ForestConfig,
    per_node: usize,
    rng: &mut ChaCha8Rng,
) -> Tree {
    let n = points.len();
    // A bootstrap sample as indices: a point drawn k times weighs k in every sum.
    let mut sample: Vec<usize> = (0..n).map(|_| rng.gen_range(0..n)).collect();
    let mut grower = Grower {
        points,
        fitness,
        config,
        per_node,
        rng,
        nodes: Vec::new(),
        features: (0..points[0].len()).collect(),
        order: Vec::with_capacity(n),
    };
    grower.grow(&mut sample, 0);
    Tree {
        nodes: grower.nodes,
    }
}

impl Grower<'_> {
    /// Grows the node of `sample` (reordered in place) and returns its index.
    fn grow(&mut self, sample: &mut [usize], depth: usize) -> usize {
        let index = self.nodes.len();
        let n = sample.len();
        let mean = sample.iter().map(|&i| self.fitness[i]).sum::<f64>() / n as f64;
        self.nodes.push(Node::Leaf(mean));
        let constant = sample
            .iter()
            .all(|&i| self.fitness[i] == self.fitness[sample[0]]);
        if depth >= self.config.max_depth
            || n < self.config.min_samples_split
            || n < 2 * self.config.min_samples_leaf
            || constant
        {
            return index;
        }
        let Some((feature, threshold)) = self.best_split(sample, mean) else {
            return index;
        };
        let mut k = 0;
        for i in 0..n {
            if self.points[sample[i]][feature] <= threshold {
                sample.swap(i, k);
                k += 1;
            }
        }
        let (l, r) = sample.split_at_mut(k);
        let left = self.grow(l, depth + 1);
        let right = self.grow(r, depth + 1);
        self.nodes[index] = Node::Split {
            feature,
            threshold,
            left,
            right,
        };
        index
    }

    /// The split of least squared error over `per_node` features drawn at random, as
    /// `(feature, threshold)`; `None` if no feature allows one.
    fn best_split(&mut self, sample: &[usize], mean: f64) -> Option<(usize, f64)> {
        let (x, n, d) = (self.points, sample.len(), self.features.len());
        let min_leaf = self.config.min_samples_leaf;
        // Maximising sum_L²/n_L + sum_R²/n_R minimises the SSE; centring on the node's mean
        // keeps that free of cancellation when the fitness has a large offset.
        let mut best: Option<(f64, usize, f64)> = None;
        let mut tried = 0;
        for i in 0..d {
            if tried == self.per_node {
                break;
            }
            // Features drawn without replacement; a constant one does not count (as sklearn).
            let j = self.rng.gen_range(i..d);
            self.features.swap(i, j);
            let f = self.features[i];
            self.order.clear();
            self.order.extend_from_slice(sample);
            self.order
                .sort_unstable_by(|&a, &b| x[a][f].total_cmp(&x[b][f]));
            if x[self.order[0]][f] == x[self.order[n - 1]][f] {
                continue;
            }
            tried += 1;
            let mut left_sum = 0.0;
            for k in 1..n {
                left_sum += self.fitness[self.order[k - 1]] - mean;
                let (a, b) = (x[self.order[k - 1]][f], x[self.order[k]][f]);
                if a == b || k < min_leaf || n - k < min_leaf {
                    continue;
                }
                // The right sum is −left_sum, as the centred total is 0 (up to rounding).
                let score = left_sum * left_sum * (1.0 / k as f64 + 1.0 / (n - k) as f64);
                if best.is_none_or(|(s, _, _)| score > s) {
                    // The midpoint, unless rounding puts it on b (then a, as sklearn).
                    let mid = 0.5 * (a + b);
                    best = Some((score, f, if mid < b { mid } else { a }));
                }
            }
        }
        best.map(|(_, f, t)| (f, t))
    }
}

/// A leaf's box `[lo, hi]` in the unit cube and its value.
struct LeafBox {
    lo: Vec<f64>,
    hi: Vec<f64>,
    value: f64,
}

fn leaf_boxes(tree: &Tree, d: usize) -> Vec<LeafBox> {
    let mut out = Vec::new();
    let mut stack = vec![(0, vec![0.0; d], vec![1.0; d])];
    while let Some((node, lo, hi)) = stack.pop() {
        match tree.nodes[node] {
            Node::Leaf(value) => out.push(LeafBox { lo, hi, value }),
            Node::Split {
                feature,
                threshold,
                left,
                right,
            } => {
                let (mut left_hi, mut right_lo) = (hi.clone(), lo.clone());
                left_hi[feature] = threshold;
                right_lo[feature] = threshold;
                stack.push((left, lo, left_hi));
                stack.push((right, right_lo, hi));
            }
        }
    }
    out
}

/// The tree's main-effect shares `V_j / V`, one per feature; `None` if `V == 0`.
fn tree_fractions(tree: &Tree, d: usize) -> Option<Vec<f64>> {
    let leaves = leaf_boxes(tree, d);
    let vols: Vec<f64> = leaves
        .iter()
        .map(|l| l.lo.iter().zip(&l.hi).map(|(a, b)| b - a).product())
        .collect();
    let mean: f64 = leaves.iter().zip(&vols).map(|(l, v)| v * l.value).sum();
    let total: f64 = leaves
        .iter()
        .zip(&vols)
        .map(|(l, v)| v * (l.value - mean).powi(2))
        .sum();
    if total <= 0.0 || !total.is_finite() {
        return None;
    }
    Some(
        (0..d)
            .map(|j| marginal_variance(&leaves, &vols, j, mean) / total)
            .collect(),
    )
}

/// The variance of `f_j`, the tree averaged over every feature but `j`.
fn marginal_variance(leaves: &[LeafBox], vols: &[f64], j: usize, mean: f64) -> f64 {
    // f_j is constant between consecutive bounds on j (the tree's thresholds on j, 0, 1).
    let mut bounds: Vec<f64> = leaves.iter().flat_map(|l| [l.lo[j], l.hi[j]]).collect();
    bounds.sort_by(f64::total_cmp);
    bounds.dedup();
    if bounds.len() == 2 {
        // Never split on j: f_j is the tree's mean, exactly (the sum below would round).
        return 0.0;
    }
    // Each leaf adds (value − mean)·vol/width_j on the run of intervals its j-side covers:
    // a difference array makes that O(leaves + intervals) rather than their product.
    let mut delta = vec![0.0; bounds.len()];
    for (l, v) in leaves.iter().zip(vols) {
        let add = (l.value - mean) * v / (l.hi[j] - l.lo[j]);
        delta[bounds.partition_point(|&b| b < l.lo[j])] += add;
        delta[bounds.partition_point(|&b| b < l.hi[j])] -= add;
    }
    let mut f = 0.0;
    let mut variance = 0.0;
    for (i, w) in bounds.windows(2).enumerate() {
        f += delta[i];
        variance += (w[1] - w[0]) * f * f;
    }
    variance
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(d: usize) -> Vec<String> {
        (0..d).map(|j| format!("x{j}")).collect()
    }

    fn uniform(n: usize, d: usize, seed: u64) -> Vec<Vec<f64>> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| (0..d).map(|_| rng.gen::<f64>()).collect())
            .collect()
    }

    fn shares(f: impl Fn(&[f64]) -> f64, n: usize, d: usize) -> Vec<f64> {
        let points = uniform(n, d, 11);
        let fitness: Vec<f64> = points.iter().map(|p| f(p)).collect();
        let result = importances(&keys(d), &points, &fitness, 5).unwrap();
        assert_eq!(
            result.iter().map(|r| r.key.clone()).collect::<Vec<_>>(),
            keys(d)
        );
        let sum: f64 = result.iter().map(|r| r.importance).sum();
        assert!((sum - 1.0).abs() < 1e-12, "shares sum to {sum}");
        assert!(result.iter().all(|r| r.std >= 0.0 && r.std.is_finite()));
        result.iter().map(|r| r.importance).collect()
    }

    #[test]
    fn only_the_first_parameter_matters() {
        let s = shares(|x| (3.0 * x[0]).sin() + x[0] * x[0], 200, 3);
        assert!(s[0] > 0.9, "{s:?}");
        assert!(s[1] < 0.05 && s[2] < 0.05, "{s:?}");
    }

    #[test]
    fn additive_shares_follow_the_variances() {
        // var(2·x0) = 4/12, var(x1) = 1/12: shares 4/5 and 1/5.
        let s = shares(|x| 2.0 * x[0] + x[1], 300, 2);
        assert!((s[0] - 0.8).abs() < 0.1, "{s:?}");
        assert!((s[1] - 0.2).abs() < 0.1, "{s:?}");
    }

    fn split(feature: usize, left: usize, right: usize) -> Node {
        let threshold = 0.5;
        Node::Split {
            feature,
            threshold,
            left,
            right,
        }
    }

    #[test]
    fn hand_built_trees() {
        use Node::Leaf;
        let step = Tree {
            nodes: vec![split(0, 1, 2), Leaf(0.0), Leaf(1.0)],
        };
        assert_eq!(tree_fractions(&step, 2), Some(vec![1.0, 0.0]));
        // x0 ≤ 0.5 → 0, else x1 ≤ 0.5 → 0, else 2. mean 0.5, V = 0.75; f_0 = (0, 1) and
        // f_1 = (0, 1) on the halves, V_0 = V_1 = 0.25: a third each, a third interaction.
        let (a, b) = (split(0, 1, 2), split(1, 3, 4));
        let nodes = vec![a, Leaf(0.0), b, Leaf(0.0), Leaf(2.0)];
        let f = tree_fractions(&Tree { nodes }, 2).unwrap();
        assert!(f.iter().all(|v| (v - 1.0 / 3.0).abs() < 1e-12), "{f:?}");
        let constant = Tree {
            nodes: vec![Leaf(3.0)],
        };
        assert_eq!(tree_fractions(&constant, 2), None);
    }

    #[test]
    fn the_seed_decides() {
        let points = uniform(60, 3, 2);
        let fitness: Vec<f64> = points.iter().map(|p| p[0] * p[1] + p[2]).collect();
        let run = |seed| importances(&keys(3), &points, &fitness, seed).unwrap();
        assert_eq!(run(9), run(9));
        assert_ne!(run(9), run(10));
    }

    #[test]
    fn bad_inputs_are_errors() {
        use ImportanceError as E;
        let (k, p) = (keys(2), uniform(8, 2, 3));
        let f: Vec<f64> = p.iter().map(|x| x[0]).collect();
        let e = |k: &[String], p: &[Vec<f64>], f: &[f64]| importances(k, p, f, 0).unwrap_err();
        // The message names the problem: checked by its start where the variant has fields.
        let says = |e: E, start: &str| assert!(e.to_string().starts_with(start), "{e}");
        assert_eq!(e(&[], &p, &f), E::NoParameters);
        let dup = ["a".to_string(), "a".to_string()];
        assert_eq!(e(&dup, &p, &f), E::DuplicateKey("a".into()));
        says(e(&k, &p, &f[..7]), "8 points but 7 fitness values");
        let (mut short, mut nan, mut out, mut inf) = (p.clone(), p.clone(), p.clone(), f.clone());
        short[3].pop();
        says(e(&k, &short, &f), "point 3 has 1 values but");
        nan[2][1] = f64::NAN;
        says(e(&k, &nan, &f), "point 2's value for \"x1\" is NaN");
        out[1][0] = 1.5;
        says(e(&k, &out, &f), "point 1's value for \"x0\" is 1.5");
        inf[4] = f64::INFINITY;
        says(e(&k, &p, &inf), "fitness 4 is inf: fitness must");
        says(e(&k, &p[..3], &f[..3]), "3 points with 3 distinct");
        says(e(&k, &p, &[2.0; 8]), "8 points with 1 distinct");
        let (mut no_trees, mut no_features) = (ForestConfig::default(), ForestConfig::default());
        (no_trees.trees, no_features.max_features) = (0, 0.0);
        for config in [no_trees, no_features] {
            let err = importances_with(&k, &p, &f, &config, 0).unwrap_err();
            says(err, "invalid forest setting");
        }
        // Fitness varying between equal points: no tree can split, nothing to share.
        let alternating: Vec<f64> = (0..8).map(|i| (i % 2) as f64).collect();
        assert_eq!(e(&k, &vec![vec![0.5, 0.5]; 8], &alternating), E::NoVariance);
        // A constant column is never split on: it gets 0, as Optuna gives a fixed parameter.
        let flat: Vec<Vec<f64>> = p.iter().map(|x| vec![0.5, x[1]]).collect();
        let s = importances(&k, &flat, &f, 0).unwrap();
        assert_eq!((s[0].importance, s[1].importance), (0.0, 1.0));
    }
}
