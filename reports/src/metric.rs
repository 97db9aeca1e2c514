//! The five per-step metrics of docs/model.md §4, as the results files name them.

/// One per-step metric, in the order of the results format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Metric {
    /// KL from the truth to the belief (nats; `inf` when the truth has probability 0).
    KlTruth,
    /// Expected number of joints whose current locking state the belief predicts.
    Correct,
    /// Joints that have not yet been at their open limit.
    NotOpened,
    /// Entropy of the belief, summed over joints (nats).
    Entropy,
    /// Joints whose most probable hypothesis is consistent with the truth.
    Classified,
}

impl Metric {
    /// All metrics in the order of the results format (and of the figures).
    pub const ALL: [Metric; 5] = [
        Metric::KlTruth,
        Metric::Correct,
        Metric::NotOpened,
        Metric::Entropy,
        Metric::Classified,
    ];

    /// Position in [`Metric::ALL`], for arrays indexed by metric.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The column name in `steps.csv`.
    pub fn column(self) -> &'static str {
        match self {
            Metric::KlTruth => "kl_truth",
            Metric::Correct => "correct",
            Metric::NotOpened => "not_opened",
            Metric::Entropy => "entropy",
            Metric::Classified => "classified",
        }
    }

    /// What the metric measures, in words, for titles.
    pub fn title(self) -> &'static str {
        match self {
            Metric::KlTruth => "KL from truth to belief",
            Metric::Correct => "locking states predicted",
            Metric::NotOpened => "joints not yet opened",
            Metric::Entropy => "belief entropy",
            Metric::Classified => "joints classified",
        }
    }

    /// The unit of the axis.
    pub fn unit(self) -> &'static str {
        match self {
            Metric::KlTruth | Metric::Entropy => "nats",
            Metric::Correct | Metric::NotOpened | Metric::Classified => "joints",
        }
    }

    /// The axis label: column name and unit.
    pub fn axis_label(self) -> String {
        format!("{} ({})", self.column(), self.unit())
    }

    /// Whether the metric counts joints (`correct`, `not_opened`, `classified`: 0 … N), and so
    /// can be shown as a fraction of the box's N joints (`--per-joint`).
    pub fn counts_joints(self) -> bool {
        self.unit() == "joints"
    }

    /// The axis label, with joint counts as fractions of N when `per_joint`.
    pub fn axis_label_for(self, per_joint: bool) -> String {
        if per_joint && self.counts_joints() {
            format!("{} (fraction of joints)", self.column())
        } else {
            self.axis_label()
        }
    }

    /// Whether the metric compares the belief with the truth, and so is empty for a trial
    /// whose truth is unknown (`kl_truth`, `correct`, `classified`).
    pub fn needs_truth(self) -> bool {
        matches!(self, Metric::KlTruth | Metric::Correct | Metric::Classified)
    }

    /// Whether `inf` is a legitimate value (only `kl_truth`: the truth has posterior 0).
    pub fn may_be_infinite(self) -> bool {
        self == Metric::KlTruth
    }
}
