//! The options that fill a trial specification (`lockbox::experiment::TrialSpec`), defined once
//! and shared by the commands that run or recompute trials — `run`, `replay` and, for its
//! candidates' script limits, `fit` — so that a flag means the same thing, with the same
//! default, wherever it is taken. The defaults are the library's (`BetaPrior::DEFAULT_ALPHA`,
//! `DEFAULT_PRIOR`, `DEFAULT_STEPS`, the exact model), which sweep files share.

use std::path::PathBuf;

use anyhow::Context;
use lockbox::belief::BetaPrior;
use lockbox::experiment::spec::{BeliefSpec, LockboxSpec, ModelSpec, Named, DEFAULT_STEPS};
use lockbox::experiment::{canonical, TrialSeeds, TrialSpec};
use lockbox::script::params::parse_assignment;
use lockbox::script::{ParamValue, Params};

use crate::robot_options::RobotOptions;
use crate::script_options::ScriptOptions;

/// The belief of a trial: its prior, Beta prior, parent sets and model.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct BeliefOptions {
    /// Prior: a built-in name or a prior script path [default: uniform].
    #[arg(long)]
    prior: Option<String>,
    /// A parameter of the prior script, `name=value` (repeatable).
    #[arg(long = "prior-param", value_name = "NAME=VALUE", value_parser = parse_assignment)]
    prior_params: Vec<(String, ParamValue)>,
    /// α = β of the Beta prior of every cell [default: 0.1] (a model that sets its own α, as
    /// `study` does, overrides it).
    #[arg(long)]
    alpha: Option<f64>,
    /// Largest parent set of the belief: 1 (one locker or none) [default], 2 or 3 (any Boolean
    /// function of up to that many joints).
    #[arg(long)]
    parents: Option<usize>,
    /// The belief model: `exact` [default] (docs/model.md) or `study` (the published study's
    /// computation; docs/reproducing-the-study.md).
    #[arg(long)]
    model: Option<String>,
    /// A switch of the belief model set over its preset, `key=value` (repeatable), e.g.
    /// `--set likelihood=pseudo`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

impl BeliefOptions {
    /// The options given on the command line, by flag (for a command that takes them only in
    /// some uses).
    pub fn given(&self) -> Vec<&'static str> {
        [
            ("--prior", self.prior.is_some()),
            ("--prior-param", !self.prior_params.is_empty()),
            ("--alpha", self.alpha.is_some()),
            ("--parents", self.parents.is_some()),
            ("--model", self.model.is_some()),
            ("--set", !self.set.is_empty()),
        ]
        .into_iter()
        .filter_map(|(flag, on)| on.then_some(flag))
        .collect()
    }

    /// The belief these options ask for, every option not given at its default.
    /// The prior script these options read, if the prior names a file.
    pub fn prior_file(&self) -> Option<&str> {
        self.prior.as_deref()
    }

    pub fn spec(&self) -> anyhow::Result<BeliefSpec> {
        let default = BeliefSpec::default();
        let preset = self.model.as_deref().unwrap_or("exact");
        let alpha = self.alpha.unwrap_or(BetaPrior::DEFAULT_ALPHA);
        BetaPrior::symmetric(alpha).context("--alpha")?;
        Ok(BeliefSpec {
            model: ModelSpec::given(preset, &self.set).context("--model/--set")?,
            alpha,
            beta: None,
            parents: self.parents.unwrap_or(default.parents),
            prior: Named {
                spec: self.prior.clone().unwrap_or(default.prior.spec),
                params: given(&self.prior_params, "--prior-param")?,
            },
        })
    }
}

/// Everything `lockbox run` asks of its trial besides where it runs.
#[derive(clap::Args)]
pub struct TrialOptions {
    /// Strategy: a native name or a script path (`strategies/maxce.rhai`); or a bound such as
    /// `oracle`.
    #[arg(long, required_unless_present = "resume")]
    pub strategy: Option<String>,
    /// A parameter of the strategy script, `name=value` (repeatable); the value is read as an
    /// integer, a float, true/false, or else text.
    #[arg(long = "param", value_name = "NAME=VALUE", value_parser = parse_assignment)]
    params: Vec<(String, ParamValue)>,
    /// Number of actions.
    #[arg(long, default_value_t = DEFAULT_STEPS)]
    steps: usize,
    /// Seed of the strategy's generator.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Seed of the simulated robot (default: the same as --seed).
    #[arg(long)]
    sim_seed: Option<u64>,
    #[command(flatten)]
    belief: BeliefOptions,
    #[command(flatten)]
    pub script: ScriptOptions,
    #[command(flatten)]
    robot: RobotOptions,
}

impl TrialOptions {
    /// The files these options name as inputs (a strategy or prior script): what no output may
    /// be written over.
    pub fn input_files(&self) -> Vec<PathBuf> {
        crate::guard::existing_files([self.strategy.as_deref(), self.belief.prior_file()])
    }

    /// The trial on `lockbox` these options ask for, its parameters canonical and the
    /// policy's role checked.
    pub fn spec(&self, lockbox: LockboxSpec) -> anyhow::Result<TrialSpec> {
        let strategy = self
            .strategy
            .as_deref()
            .context("--strategy: name the strategy")?;
        let mut spec = TrialSpec::new(lockbox, strategy);
        spec.policy.params = given(&self.params, "--param")?;
        spec.belief = self.belief.spec()?;
        spec.steps = self.steps;
        spec.seeds = TrialSeeds {
            sim: self.sim_seed.unwrap_or(self.seed),
            strategy: self.seed,
        };
        spec.detection = self.robot.detection()?.into();
        spec.limits = self.script.limits().into();
        canonical(spec).context("--strategy/--param/--prior")
    }
}

/// The parameters given with `option`, each once.
fn given(assignments: &[(String, ParamValue)], option: &str) -> anyhow::Result<Params> {
    let mut params = Params::new();
    for (name, value) in assignments {
        if params.insert(name.clone(), value.clone()).is_some() {
            anyhow::bail!("{option} {name}=…: given twice; give each parameter once");
        }
    }
    Ok(params)
}
