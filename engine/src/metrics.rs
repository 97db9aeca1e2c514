//! The per-step metrics of docs/model.md §4: those of the belief alone, and those that compare
//! it with the ground truth (left empty when the truth is unknown, as with a real robot).

mod variants;

pub use variants::{free_at, measure_under};

use crate::belief::{math::log_sum_exp, Belief};
use crate::config::Config;
use crate::history::EverOpen;
use crate::tie::tied;
use crate::truth::Truth;

/// The five metrics of docs/model.md §4 at one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// `−Σ_j ln b_t(D^j ∈ T_j)`, nats (`inf` if the truth has posterior 0); `None` without a truth.
    pub kl_truth: Option<f64>,
    /// `Σ_j P_t(ℓ^j = ℓ^j_true(c_t) | h_t)`, expected correctly predicted locking states; `None`
    /// without a truth.
    pub correct: Option<f64>,
    /// Joints that have not yet been at their open limit.
    pub not_opened: usize,
    /// `Σ_j H[b_t(D^j)]`, nats.
    pub entropy: f64,
    /// Joints whose most probable hypothesis is consistent with the truth (ties count
    /// fractionally); `None` without a truth.
    pub classified: Option<f64>,
}

/// The metrics that compare a belief with the truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthMetrics {
    /// See [`Metrics::kl_truth`].
    pub kl_truth: f64,
    /// See [`Metrics::correct`].
    pub correct: f64,
    /// See [`Metrics::classified`].
    pub classified: f64,
}

/// Measures the metrics of `belief` at configuration `config`, given the joints that have been
/// open so far; the truth metrics only when `truth` is known.
pub fn measure(
    belief: &Belief,
    truth: Option<&Truth>,
    config: &Config,
    ever_open: &EverOpen,
) -> Metrics {
    let against = truth.map(|truth| against_truth(belief, truth, config));
    Metrics {
        kl_truth: against.map(|m| m.kl_truth),
        correct: against.map(|m| m.correct),
        not_opened: ever_open.never_opened(belief.n_joints()),
        entropy: belief.entropy(),
        classified: against.map(|m| m.classified),
    }
}

/// The metrics that need the truth.
///
/// With a stochastic truth, `correct` takes the expectation over the true locking state:
/// `q P + (1−q)(1−P)` with `q` the true and `P` the predicted locking probability.
pub fn against_truth(belief: &Belief, truth: &Truth, config: &Config) -> TruthMetrics {
    let space = belief.space();
    let n = belief.n_joints();
    let mut kl_truth = 0.0;
    let mut correct = 0.0;
    let mut classified = 0.0;
    let mut consistent_logs = Vec::with_capacity(space.len());
    for j in 0..n {
        let lockers = truth.lockers(j);
        let log_post = belief.joint(j).log_posterior();
        consistent_logs.clear();
        consistent_logs.extend(
            (0..space.len())
                .filter(|&h| space.consistent(h, lockers))
                .map(|h| log_post[h]),
        );
        kl_truth -= log_sum_exp(&consistent_logs);

        let q = truth.lock_probability(j, config);
        let p = belief.predictive_locked(j, config);
        correct += q * p + (1.0 - q) * (1.0 - p);

        classified += classified_fraction(belief.posterior(j), |h| space.consistent(h, lockers));
    }
    TruthMetrics {
        kl_truth,
        correct,
        classified,
    }
}

/// The joints whose true lockers a belief of parent sets of at most `parents` joints cannot
/// name (more lockers than that): where the truth lies outside the belief's model.
pub fn outside_model(truth: &Truth, parents: usize) -> Vec<usize> {
    (0..truth.n_joints())
        .filter(|&j| truth.lockers(j).len() > parents)
        .collect()
}

/// What to tell a reader of the metrics when the truth lies outside the belief's model
/// (docs/model.md §4, "When the truth lies outside the model's space"), naming the joints by
/// `names`; `None` when every joint's true lockers are a hypothesis.
pub fn outside_model_notice(truth: &Truth, parents: usize, names: &[String]) -> Option<String> {
    let outside = outside_model(truth, parents);
    let widest = outside.iter().map(|&j| truth.lockers(j).len()).max()?;
    let name = |j: usize| {
        names
            .get(j)
            .cloned()
            .unwrap_or_else(|| format!("joint {j}"))
    };
    let joints: Vec<String> = outside
        .iter()
        .map(|&j| {
            let lockers: Vec<String> = truth.lockers(j).iter().map(|&k| name(k)).collect();
            format!("{} (locked by {})", name(j), lockers.join(" and "))
        })
        .collect();
    Some(format!(
        "the truth lies outside the belief's model: {} {} more lockers than parents = {parents} \
         can name. kl_truth and classified then count any one true locker as right: they say \
         whether the belief found a real locker, not the structure (classified = N does not mean \
         the structure was found); correct compares models on equal terms. With parents = \
         {widest} the truth is one of the hypotheses (docs/model.md §4).",
        joints.join(", "),
        if outside.len() == 1 { "has" } else { "have" },
    ))
}

/// The fraction of the most probable hypotheses (ties by [`tied`]) that are consistent.
fn classified_fraction(posterior: &[f64], consistent: impl Fn(usize) -> bool) -> f64 {
    let best = posterior.iter().copied().fold(0.0, f64::max);
    let (mut ties, mut good) = (0, 0);
    for (h, &p) in posterior.iter().enumerate() {
        if tied(p, best) {
            ties += 1;
            good += consistent(h) as usize;
        }
    }
    good as f64 / ties as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_notice_names_the_joints_a_belief_cannot_hold() {
        // either-5: j3 is locked by j1 and j2 together; every other joint by at most one.
        let text = include_str!("../../lockboxes/either-5.toml");
        let layout = crate::layout::Layout::parse(text, "either-5.toml").unwrap();
        let truth = layout.truth();
        assert_eq!(outside_model(&truth, 1), [3]);
        assert!(outside_model(&truth, 2).is_empty());
        let notice = outside_model_notice(&truth, 1, &layout.names()).unwrap();
        assert!(
            notice.contains("j3 (locked by j1 and j2) has more lockers than parents = 1"),
            "{notice}"
        );
        assert!(notice.contains("With parents = 2 the truth is one of the hypotheses"));
        assert_eq!(outside_model_notice(&truth, 2, &layout.names()), None);
        // serial-4 is a chain: one locker each, inside the 1-to-1 model.
        let text = include_str!("../../lockboxes/serial-4.toml");
        let serial = crate::layout::Layout::parse(text, "serial-4.toml").unwrap();
        assert_eq!(
            outside_model_notice(&serial.truth(), 1, &serial.names()),
            None
        );
    }
    use crate::belief::BetaPrior;
    use crate::test_support::chain;
    use crate::truth::DiscreteRule;

    fn chain3() -> Truth {
        chain(3)
    }

    fn uniform(n: usize) -> Belief {
        crate::test_support::uniform_belief(n, BetaPrior::default())
    }

    #[test]
    fn metrics_of_the_prior_by_hand() {
        // Uniform over 4 hypotheses for each of 3 joints; exactly one consistent each.
        // kl_truth = 3 ln 4; entropy = 3 ln 4; predictive 1/2 everywhere → correct = 3/2;
        // every hypothesis ties → classified = 3 · 1/4; nothing opened yet → not_opened = 3.
        let start = EverOpen::starting_at(Config::CLOSED);
        let m = measure(&uniform(3), Some(&chain3()), &Config::CLOSED, &start);
        assert!((m.kl_truth.unwrap() - 3.0 * 4f64.ln()).abs() < 1e-12);
        assert!((m.entropy - 3.0 * 4f64.ln()).abs() < 1e-12);
        assert!((m.correct.unwrap() - 1.5).abs() < 1e-12);
        assert!((m.classified.unwrap() - 0.75).abs() < 1e-12);
        assert_eq!(m.not_opened, 3);
        // Without a truth the belief's own metrics are the same and the rest are empty.
        let blind = measure(&uniform(3), None, &Config::CLOSED, &start);
        assert_eq!(
            (blind.kl_truth, blind.correct, blind.classified),
            (None, None, None)
        );
        assert_eq!((blind.entropy, blind.not_opened), (m.entropy, m.not_opened));
    }

    #[test]
    fn metrics_after_learning_joint_one() {
        // Joint 1: locked at 000, unlocked at 100 → posterior (1/9, 2/3, 1/9, 1/9) (see belief
        // tests); the truth "joint 0" is hypothesis 1, the argmax: classified 1 for joint 1.
        let mut b = uniform(3);
        b.observe(1, &Config::from_word(0b000), true);
        b.observe(1, &Config::from_word(0b001), false);
        let opened = EverOpen::starting_at(Config::from_word(0b011));
        let m = measure(&b, Some(&chain3()), &Config::from_word(0b011), &opened);
        let expected_kl = 2.0 * 4f64.ln() - (2.0f64 / 3.0).ln();
        assert!((m.kl_truth.unwrap() - expected_kl).abs() < 1e-12);
        assert!((m.classified.unwrap() - (0.25 + 1.0 + 0.25)).abs() < 1e-12);
        assert_eq!(m.not_opened, 1);
        assert!(!opened.includes_all(chain3().goals()));
        assert!(EverOpen::starting_at(Config::from_word(0b100)).includes_all(chain3().goals()));
    }

    #[test]
    fn several_true_lockers_count_any_of_them() {
        let rule = |locker| DiscreteRule {
            locker,
            target: 2,
            engages_when_closed: true,
            engages_when_open: false,
            probability: 1.0,
            group: None,
        };
        let truth = Truth::new(3, vec![rule(0), rule(1)], vec![2], Config::CLOSED);
        // Joint 2 consistent with hypotheses 1 and 2 (lockers 0 and 1): b = 1/2 → −ln(1/2).
        let m = against_truth(&uniform(3), &truth, &Config::CLOSED);
        let expected = 2.0 * 4f64.ln() + 2f64.ln();
        assert!((m.kl_truth - expected).abs() < 1e-12);
        // Ties over all 4: joint 2 classified 2/4.
        assert!((m.classified - (0.25 + 0.25 + 0.5)).abs() < 1e-12);
    }
}
