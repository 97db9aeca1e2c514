//! Driver scripts: experiments that run their own loop with the robot action API.
//!
//! Drivers sit above both the script host (whose sandbox and API they extend) and experiments
//! (whose trials they run), so they are their own module and neither of those depends on them.
//!
//! `lockbox script FILE [ARGS]` runs a script's top-level code with everything strategy scripts
//! see plus: `load_layout(path)`, `sim_robot(layout, seed)`, `robot.actuate(j)` (an
//! `Observation`), `new_belief(layout, prior, alpha)`, `belief.observe(obs)`,
//! `connect_robot(address, timeout)` (a robot over the protocol, docs/robot-protocol.md; only
//! one the command line granted),
//! `new_strategy(spec, layout, seed[, params])` with `s.select(belief, history)`,
//! `metrics(belief, layout, config, ever_open)` and `run_trial(layout, strategy, prior, steps,
//! seed)` or `run_trial(layout, #{ strategy: …, params: #{ … }, model: …, … })` (a whole trial
//! specification, run as `lockbox run` runs it). `ARGS` holds the
//! command-line arguments (scripts/README.md documents every object and property). Files can
//! be read only as layouts and scripts; nothing is written; a driver cannot `import`. A belief,
//! observation or history of another box than the call needs is an error, not a panic. The
//! whole run is one call for the limits. Printing goes where the caller says: the library
//! never prints.

use std::path::Path;
use std::sync::{Arc, Mutex};

use rhai::{Array, Dynamic, Engine, Map, Scope, FLOAT, INT};
use thiserror::Error;

use crate::belief::hypothesis::parents_size;
use crate::belief::{Belief, BeliefModel, BetaPrior, HypothesisSpace, PriorContext};
use crate::bridge::{Address, RemoteRobot, RobotGrants};
use crate::config::Config;
use crate::experiment::spec::{LockboxSpec, ModelSpec};
use crate::experiment::{canonical_on, run, TrialSeeds, TrialSpec, Watch};
use crate::history::{EverOpen, Step};
use crate::layout::Layout;
use crate::metrics::{self, Metrics};
use crate::resolve;
use crate::rng::{rng_from_seed, TrialRng};
use crate::robot::{config_at, BoxDescription, Observation, Robot, Tracker, TrialRobot};
use crate::script::context::lock;
use crate::script::convert::{api_error, joint, ApiResult};
use crate::script::engine::sandboxed_engine;
use crate::script::errors::{ScriptError, ScriptLoadError};
use crate::script::guard::Deadline;
use crate::script::load::{self, Unit};
use crate::script::locate;
use crate::script::params::label;
use crate::script::ScriptHost;
use crate::script::{ParamValue, Params, ScriptBelief, ScriptConfig};
use crate::sim::SimRobot;
use crate::strategy::{DecisionContext, Strategy};

/// Why a driver script failed.
#[derive(Debug, Error)]
pub enum DriverError {
    /// It could not be loaded.
    #[error(transparent)]
    Load(#[from] ScriptLoadError),
    /// It failed while running.
    #[error(transparent)]
    Run(#[from] ScriptError),
}

/// Runs the driver script at `path` with `ARGS = args`; `print` receives what it prints. The
/// strategy and prior scripts it runs run on `host` (their messages go to its sink), and the
/// whole run is one call within `host`'s limits. No robot is granted: `connect_robot` is
/// refused (see [`run_driver_allowing`]).
pub fn run_driver(
    path: &Path,
    args: &[String],
    host: &ScriptHost,
    print: impl Fn(&str) + Send + Sync + 'static,
) -> Result<(), DriverError> {
    run_driver_allowing(path, args, host, &RobotGrants::none(), print)
}

/// Runs the driver script at `path`, whose `connect_robot` may reach the robots of `robots`
/// only (the command line's `--allow-robot`): a script never starts a program or opens a
/// connection on its own.
pub fn run_driver_allowing(
    path: &Path,
    args: &[String],
    host: &ScriptHost,
    robots: &RobotGrants,
    print: impl Fn(&str) + Send + Sync + 'static,
) -> Result<(), DriverError> {
    let limits = host.limits();
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|cause| ScriptLoadError::Read {
        path: shown.clone(),
        cause,
    })?;
    let engine = driver_engine(host, robots, print);
    let mut scope = Scope::new();
    let argv: Array = args.iter().map(|a| Dynamic::from(a.clone())).collect();
    scope.push_constant("ARGS", argv);
    let script = load::compile(&engine, &scope, &text, &shown, &Unit::Driver)?;
    locate::reset();
    // The whole run is one call: one time limit (strategy scripts it runs get their own).
    let _deadline = Deadline::start(limits);
    engine
        .run_ast_with_scope(&mut scope, &script.ast)
        .map_err(|err| {
            let trace = locate::is_unpositioned_limit(&err).then(locate::last);
            ScriptError::from_eval_traced(&shown, &err, limits, trace.as_ref(), false)
        })?;
    Ok(())
}

/// The engine of driver scripts: the sandbox, the driver API (`connect_robot` to `robots`
/// only), `print`/`debug` to `print`, and the position tracer (a driver cannot be re-run to
/// locate a limit: it has side effects).
pub(crate) fn driver_engine(
    host: &ScriptHost,
    robots: &RobotGrants,
    print: impl Fn(&str) + Send + Sync + 'static,
) -> Engine {
    let mut engine = sandboxed_engine(host.limits());
    locate::install_tracer(&mut engine);
    let print = Arc::new(print);
    let debug = print.clone();
    engine.on_print(move |text| print(text));
    engine.on_debug(move |text, _, at| debug(&format!("[debug {at}] {text}")));
    register(&mut engine, host.clone(), robots.clone());
    engine
}

/// A layout as driver scripts see it.
#[derive(Clone)]
pub(crate) struct ScriptLayout(Arc<Layout>);

/// A robot (simulated, or reached over the protocol); copies of it in a script are the same
/// robot.
#[derive(Clone)]
pub(crate) struct ScriptRobot {
    robot: Arc<Mutex<DriverRobot>>,
    n: usize,
}

/// A robot and where it last left the joints (from its start, reset or last action).
struct DriverRobot {
    robot: Box<dyn Robot + Send>,
    tracker: Tracker,
}

impl DriverRobot {
    fn simulated(sim: SimRobot) -> DriverRobot {
        let mut tracker = Tracker::new(sim.describe());
        tracker.place(sim.positions());
        DriverRobot {
            robot: Box::new(sim),
            tracker,
        }
    }

    fn actuate(&mut self, j: usize) -> Result<Observation, crate::robot::RobotError> {
        let perceived = self.robot.actuate(j)?;
        self.tracker.observe(j, &perceived)
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<(), crate::robot::RobotError> {
        let positions = self.robot.reset(seed)?;
        self.tracker.start(positions).map(drop)
    }

    /// The configuration the joints show.
    fn config(&self) -> Config {
        config_at(self.tracker.joints(), self.tracker.positions())
    }
}

/// What one `actuate` observed.
#[derive(Clone)]
pub(crate) struct ScriptObservation {
    obs: Arc<Observation>,
    n: usize,
}

impl ScriptObservation {
    fn step(&self) -> Step {
        let o = &self.obs;
        Step {
            joint: o.joint,
            config_before: o.config_before.clone(),
            config_after: o.config_after.clone(),
            observed: o.perceived_locked,
            moved: o.moved,
        }
    }
}

/// A strategy (native or script) with its own generator, for drivers that decide step by step.
#[derive(Clone)]
pub(crate) struct ScriptStrategyHandle {
    inner: Arc<Mutex<(Box<dyn Strategy + Send>, TrialRng)>>,
    description: Arc<BoxDescription>,
    name: String,
}

fn metrics_map(m: &Metrics) -> Map {
    let maybe = |x: Option<f64>| x.map_or(Dynamic::UNIT, Dynamic::from);
    let mut map = Map::new();
    map.insert("kl_truth".into(), maybe(m.kl_truth));
    map.insert("correct".into(), maybe(m.correct));
    map.insert("not_opened".into(), Dynamic::from(m.not_opened as INT));
    map.insert("entropy".into(), Dynamic::from(m.entropy));
    map.insert("classified".into(), maybe(m.classified));
    map
}

fn observed(value: Option<bool>) -> Dynamic {
    value.map_or(Dynamic::UNIT, Dynamic::from)
}

/// A parent-set size given by a script ([`parents_size`]).
fn parents_of(what: &str, parents: INT) -> ApiResult<usize> {
    parents_size(parents).map_err(|e| api_error(format!("{what}: {e}")))
}

fn new_belief(
    layout: &Layout,
    prior: &str,
    alpha: FLOAT,
    parents: usize,
    host: &ScriptHost,
) -> ApiResult<ScriptBelief> {
    let beta = BetaPrior::symmetric(alpha).map_err(|e| api_error(format!("new_belief: {e}")))?;
    let mut prior = resolve::prior_in(prior, host).map_err(|e| api_error(e.to_string()))?;
    let ctx = PriorContext::new(layout.box_description()).with_parents(parents);
    let space = Arc::new(HypothesisSpace::with_parents(layout.n_joints(), parents));
    let belief =
        Belief::new(space, beta, prior.as_mut(), &ctx).map_err(|e| api_error(e.to_string()))?;
    Ok(ScriptBelief::new(Arc::new(belief), layout.initial_config()))
}

/// Parameters a driver passes as an object map, `#{ c: 0.1 }`: each an integer, a float, a
/// boolean or a string.
fn params_of(call: &str, map: &Map) -> ApiResult<Params> {
    map.iter()
        .map(|(name, value)| {
            let value = if let Ok(i) = value.as_int() {
                ParamValue::Int(i)
            } else if let Ok(x) = value.as_float() {
                ParamValue::Float(x)
            } else if let Ok(b) = value.as_bool() {
                ParamValue::Bool(b)
            } else if let Some(text) = value.clone().try_cast::<rhai::ImmutableString>() {
                ParamValue::Str(text.to_string())
            } else {
                return Err(api_error(format!(
                    "{call}: parameter {name:?} is {}; give a number, a boolean or a string",
                    value.type_name()
                )));
            };
            Ok((name.to_string(), value))
        })
        .collect()
}

/// The trial a driver's `run_trial(layout, #{ … })` describes: `strategy` (required), and
/// optionally `params`, `prior`, `prior_params`, `steps`, `seed`, `sim_seed`, `alpha`,
/// `parents` and `model` (`"study"`, `"exact+likelihood=pseudo"`), each defaulting as on the
/// command line.
fn spec_of(layout: &Layout, options: &Map, host: &ScriptHost) -> ApiResult<TrialSpec> {
    const KEYS: &[&str] = &[
        "strategy",
        "params",
        "prior",
        "prior_params",
        "steps",
        "seed",
        "sim_seed",
        "alpha",
        "parents",
        "model",
    ];
    let fail = |message: String| api_error(format!("run_trial: {message}"));
    if let Some(key) = options.keys().find(|k| !KEYS.contains(&k.as_str())) {
        return Err(fail(format!(
            "unknown option {key:?}; the options are {}",
            KEYS.join(", ")
        )));
    }
    let text = |key: &str| -> ApiResult<Option<String>> {
        options
            .get(key)
            .map(|v| {
                v.clone()
                    .try_cast::<rhai::ImmutableString>()
                    .map(|s| s.to_string())
                    .ok_or_else(|| fail(format!("{key} must be a string, not {}", v.type_name())))
            })
            .transpose()
    };
    let whole = |key: &str| -> ApiResult<Option<INT>> {
        options
            .get(key)
            .map(|v| {
                v.as_int()
                    .map_err(|t| fail(format!("{key} must be a whole number, not {t}")))
            })
            .transpose()
    };
    let map = |key: &str| -> ApiResult<Params> {
        match options.get(key) {
            None => Ok(Params::new()),
            Some(v) => match v.clone().try_cast::<Map>() {
                Some(m) => params_of(&format!("run_trial: {key}"), &m),
                None => Err(fail(format!(
                    "{key} must be an object map such as #{{ c: 0.1 }}"
                ))),
            },
        }
    };
    let strategy = text("strategy")?
        .ok_or_else(|| fail("name the strategy: #{ strategy: \"maxce\" }".into()))?;
    let mut spec = TrialSpec::new(LockboxSpec::of_layout(layout, None), &strategy);
    spec.policy.params = map("params")?;
    if let Some(prior) = text("prior")? {
        spec.belief.prior.spec = prior;
    }
    spec.belief.prior.params = map("prior_params")?;
    if let Some(steps) = whole("steps")? {
        spec.steps =
            usize::try_from(steps).map_err(|_| fail(format!("steps must be ≥ 0, got {steps}")))?;
    }
    let seed = whole("seed")?.unwrap_or(0) as u64;
    spec.seeds = TrialSeeds {
        sim: whole("sim_seed")?.map_or(seed, |s| s as u64),
        strategy: seed,
    };
    if let Some(alpha) = options.get("alpha") {
        spec.belief.alpha = alpha
            .as_float()
            .or_else(|_| alpha.as_int().map(|i| i as FLOAT))
            .map_err(|t| fail(format!("alpha must be a number, not {t}")))?;
    }
    if let Some(parents) = whole("parents")? {
        spec.belief.parents = parents_of("run_trial", parents)?;
    }
    if let Some(model) = text("model")? {
        let written = BeliefModel::from_written(&model).map_err(|e| fail(e.to_string()))?;
        spec.belief.model = ModelSpec::labelled(&written, Some(model));
    }
    spec.limits = (*host.limits()).into();
    canonical_on(spec, host).map_err(|e| fail(e.to_string()))
}

/// Runs `spec` on the simulated robot of `layout` and sums it up for a driver script.
fn trial_summary(layout: &Layout, spec: &TrialSpec, host: &ScriptHost) -> ApiResult<Map> {
    let truth = layout.truth();
    let mut robot = spec
        .sim_robot(layout)
        .map_err(|e| api_error(format!("run_trial: {e}")))?;
    let watch = Watch {
        scripts: Some(host),
        ..Watch::default()
    };
    let record = run(spec, TrialRobot::knowing(&mut robot), Some(&truth), watch)
        .map_err(|e| api_error(format!("run_trial: {e}")))?;
    let mut summary = Map::new();
    summary.insert("solved".into(), Dynamic::from(record.solved));
    summary.insert(
        "steps_to_open".into(),
        record
            .steps_to_open
            .map_or(Dynamic::UNIT, |t| Dynamic::from(t as INT)),
    );
    let joints: Array = record
        .rows
        .iter()
        .filter_map(|r| r.joint)
        .map(|j| Dynamic::from(j as INT))
        .collect();
    summary.insert("joints".into(), Dynamic::from(joints));
    let rows: Array = record
        .rows
        .iter()
        .map(|r| {
            let mut row = metrics_map(&r.metrics);
            row.insert("step".into(), Dynamic::from(r.step as INT));
            row.insert(
                "joint".into(),
                r.joint.map_or(Dynamic::UNIT, |j| Dynamic::from(j as INT)),
            );
            row.insert("observed".into(), observed(r.observed));
            Dynamic::from(row)
        })
        .collect();
    summary.insert("rows".into(), Dynamic::from(rows));
    let last = record
        .rows
        .last()
        .expect("a trial has a row for t = 0")
        .metrics;
    summary.insert("last".into(), Dynamic::from(metrics_map(&last)));
    Ok(summary)
}

/// A strategy handle for a driver: `spec` given `params`, its generator seeded with `seed`.
fn new_strategy(
    spec: &str,
    params: &Params,
    layout: &Layout,
    seed: INT,
    host: &ScriptHost,
) -> ApiResult<ScriptStrategyHandle> {
    let (_, params) = resolve::canonical_policy(spec, params, host)
        .map_err(|e| api_error(format!("new_strategy: {e}")))?;
    let policy = resolve::policy_with(spec, &params, Some(&layout.truth()), host)
        .map_err(|e| api_error(e.to_string()))?;
    Ok(ScriptStrategyHandle {
        name: label(&resolve::display_name(spec), &params),
        inner: Arc::new(Mutex::new((policy.strategy, rng_from_seed(seed as u64)))),
        description: Arc::new(layout.box_description()),
    })
}

fn register(engine: &mut Engine, host: ScriptHost, robots: RobotGrants) {
    engine
        .register_type_with_name::<ScriptLayout>("Layout")
        .register_get("name", |l: &mut ScriptLayout| l.0.name().to_string())
        .register_get("family", |l: &mut ScriptLayout| l.0.family().to_string())
        .register_get("n", |l: &mut ScriptLayout| l.0.n_joints() as INT)
        .register_get("names", |l: &mut ScriptLayout| -> Array {
            l.0.names().into_iter().map(Dynamic::from).collect()
        })
        .register_get("goals", |l: &mut ScriptLayout| -> Array {
            l.0.goals()
                .iter()
                .map(|&g| Dynamic::from(g as INT))
                .collect()
        })
        .register_get("initial_config", |l: &mut ScriptLayout| {
            ScriptConfig::new(l.0.initial_config(), l.0.n_joints())
        })
        .register_fn(
            "distance",
            |l: &mut ScriptLayout, i: INT, k: INT| -> ApiResult<FLOAT> {
                let n = l.0.n_joints();
                Ok(l.0.distance(joint(i, n)?, joint(k, n)?))
            },
        )
        .register_fn("to_string", |l: &mut ScriptLayout| {
            format!("Layout({}, {} joints)", l.0.name(), l.0.n_joints())
        });
    engine.register_fn("load_layout", |path: &str| -> ApiResult<ScriptLayout> {
        Layout::load(Path::new(path))
            .map(|l| ScriptLayout(Arc::new(l)))
            .map_err(|e| api_error(e.to_string()))
    });

    engine
        .register_type_with_name::<ScriptRobot>("Robot")
        .register_fn(
            "actuate",
            |r: &mut ScriptRobot, j: INT| -> ApiResult<ScriptObservation> {
                let j = joint(j, r.n)?;
                let obs = lock(&r.robot)
                    .actuate(j)
                    .map_err(|e| api_error(e.to_string()))?;
                Ok(ScriptObservation {
                    obs: Arc::new(obs),
                    n: r.n,
                })
            },
        )
        .register_fn("reset", |r: &mut ScriptRobot, seed: INT| -> ApiResult<()> {
            lock(&r.robot)
                .reset(Some(seed as u64))
                .map_err(|e| api_error(e.to_string()))
        })
        .register_get("names", |r: &mut ScriptRobot| -> Array {
            let names = lock(&r.robot).robot.describe();
            names.into_iter().map(|j| Dynamic::from(j.name)).collect()
        })
        .register_get("config", |r: &mut ScriptRobot| {
            ScriptConfig::new(lock(&r.robot).config(), r.n)
        })
        .register_get("positions", |r: &mut ScriptRobot| -> Array {
            lock(&r.robot)
                .tracker
                .positions()
                .iter()
                .map(|&q| Dynamic::from(q))
                .collect()
        });
    engine.register_fn("sim_robot", |layout: ScriptLayout, seed: INT| ScriptRobot {
        robot: Arc::new(Mutex::new(DriverRobot::simulated(SimRobot::new(
            &layout.0,
            rng_from_seed(seed as u64),
        )))),
        n: layout.0.n_joints(),
    });
    // A real robot over the protocol, if the command line granted it (scripts travel: one
    // sent by someone else must not run a command or connect out): connected, reset, ready
    // to step. Strategy and prior scripts run in engines without this function.
    engine.register_fn(
        "connect_robot",
        move |address: &str, timeout: FLOAT| -> ApiResult<ScriptRobot> {
            if !(timeout.is_finite() && timeout > 0.0) {
                return Err(api_error(format!(
                    "connect_robot: timeout {timeout} is not a number of seconds > 0"
                )));
            }
            let address = Address::parse(address).map_err(api_error)?;
            robots
                .check(&address, &address.to_string())
                .map_err(|why| api_error(format!("connect_robot: {why}")))?;
            let timeout = std::time::Duration::from_secs_f64(timeout);
            let remote =
                RemoteRobot::connect(&address, timeout).map_err(|e| api_error(e.to_string()))?;
            let n = remote.describe().len();
            let mut robot = DriverRobot {
                tracker: Tracker::new(remote.describe()),
                robot: Box::new(remote),
            };
            robot.reset(None).map_err(|e| api_error(e.to_string()))?;
            Ok(ScriptRobot {
                robot: Arc::new(Mutex::new(robot)),
                n,
            })
        },
    );

    engine
        .register_type_with_name::<ScriptObservation>("Observation")
        .register_get("joint", |o: &mut ScriptObservation| o.obs.joint as INT)
        .register_get("locked", |o: &mut ScriptObservation| {
            observed(o.obs.perceived_locked)
        })
        .register_get("observed", |o: &mut ScriptObservation| {
            observed(o.obs.perceived_locked)
        })
        .register_get("moved", |o: &mut ScriptObservation| o.obs.moved)
        .register_get("distance", |o: &mut ScriptObservation| o.obs.distance)
        .register_get("config_before", |o: &mut ScriptObservation| {
            ScriptConfig::new(o.obs.config_before.clone(), o.n)
        })
        .register_get("config_after", |o: &mut ScriptObservation| {
            ScriptConfig::new(o.obs.config_after.clone(), o.n)
        })
        .register_get("failed_phase", |o: &mut ScriptObservation| {
            o.obs
                .failed_phase
                .map_or(Dynamic::UNIT, |p| Dynamic::from(p.name().to_string()))
        })
        .register_fn("to_string", describe_observation)
        .register_fn("to_debug", describe_observation);

    let host1 = host.clone();
    engine.register_fn(
        "new_belief",
        move |layout: ScriptLayout, prior: &str, alpha: FLOAT| {
            new_belief(&layout.0, prior, alpha, 1, &host1)
        },
    );
    let host2 = host.clone();
    engine.register_fn("new_belief", move |layout: ScriptLayout, prior: &str| {
        new_belief(&layout.0, prior, BetaPrior::default().alpha, 1, &host2)
    });
    // `new_belief(layout, prior, alpha, parents)`: a belief over parent sets of up to `parents`.
    let host3 = host.clone();
    engine.register_fn(
        "new_belief",
        move |layout: ScriptLayout, prior: &str, alpha: FLOAT, parents: INT| {
            let parents = parents_of("new_belief", parents)?;
            new_belief(&layout.0, prior, alpha, parents, &host3)
        },
    );
    // `b.observe(obs)`: adds what the robot perceived (nothing if a phase failed) and moves the
    // belief to the configuration the robot is in now.
    engine.register_fn(
        "observe",
        |b: &mut ScriptBelief, obs: ScriptObservation| -> ApiResult<()> {
            same_box("b.observe(obs)", b.n(), "the observation", obs.n)?;
            let o = &obs.obs;
            if let Some(locked) = o.perceived_locked {
                b.observe(joint(o.joint as INT, b.n())?, &o.config_before, locked);
            }
            b.set_config(o.config_after.clone());
            Ok(())
        },
    );
    engine.register_fn(
        "metrics",
        |b: ScriptBelief,
         layout: ScriptLayout,
         config: ScriptConfig,
         ever_open: ScriptConfig|
         -> ApiResult<Map> {
            let n = layout.0.n_joints();
            same_box("metrics(belief, layout, …)", n, "the belief", b.n())?;
            same_box("metrics(…, config, …)", n, "the configuration", config.n)?;
            same_box("metrics(…, ever_open)", n, "ever_open", ever_open.n)?;
            Ok(metrics_map(&metrics::measure(
                b.belief(),
                Some(&layout.0.truth()),
                &config.config,
                &EverOpen::starting_at(ever_open.config),
            )))
        },
    );

    engine
        .register_type_with_name::<ScriptStrategyHandle>("Strategy")
        .register_get("name", |s: &mut ScriptStrategyHandle| s.name.clone())
        .register_fn("select", |s: &mut ScriptStrategyHandle, b: ScriptBelief, history: Array| -> ApiResult<INT> {
            let n = s.description.n_joints();
            same_box("s.select(belief, history)", n, "the belief", b.n())?;
            let observations: Vec<ScriptObservation> = history
                .iter()
                .map(|h| h.clone().try_cast::<ScriptObservation>())
                .collect::<Option<_>>()
                .ok_or_else(|| api_error("s.select(belief, history): history must be an array of the observations robot.actuate returned"))?;
            for o in &observations {
                same_box("s.select(belief, history)", n, "an observation of the history", o.n)?;
            }
            let steps: Vec<Step> = observations.iter().map(ScriptObservation::step).collect();
            let ctx = DecisionContext { belief: b.belief(), config: b.config().clone(), step: steps.len(), history: &steps, description: &s.description };
            let mut guard = lock(&s.inner);
            let (strategy, rng) = &mut *guard;
            let joint = strategy.select(&ctx, rng, &mut Vec::new()).map_err(|e| api_error(e.to_string()))?;
            Ok(joint as INT)
        });
    let host4 = host.clone();
    engine.register_fn(
        "new_strategy",
        move |spec: &str, layout: ScriptLayout, seed: INT| {
            new_strategy(spec, &Params::new(), &layout.0, seed, &host4)
        },
    );
    // `new_strategy(path, layout, seed, #{ c: 0.1 })`: a script given its parameters.
    let host5 = host.clone();
    engine.register_fn(
        "new_strategy",
        move |spec: &str, layout: ScriptLayout, seed: INT, params: Map| {
            let params = params_of("new_strategy", &params)?;
            new_strategy(spec, &params, &layout.0, seed, &host5)
        },
    );

    // `run_trial(layout, strategy, prior, steps, seed[, alpha[, parents]])`, and
    // `run_trial(layout, #{ strategy: …, params: #{ … }, … })` for every other setting.
    let host_p = host.clone();
    let positional = move |layout: &Layout,
                           strategy: &str,
                           prior: &str,
                           steps: INT,
                           seed: INT,
                           alpha: FLOAT,
                           parents: INT| {
        let mut options = Map::new();
        options.insert("strategy".into(), Dynamic::from(strategy.to_string()));
        options.insert("prior".into(), Dynamic::from(prior.to_string()));
        options.insert("steps".into(), Dynamic::from(steps));
        options.insert("seed".into(), Dynamic::from(seed));
        options.insert("alpha".into(), Dynamic::from(alpha));
        options.insert("parents".into(), Dynamic::from(parents));
        trial_summary(layout, &spec_of(layout, &options, &host_p)?, &host_p)
    };
    let default_alpha = BetaPrior::DEFAULT_ALPHA;
    let positional1 = positional.clone();
    engine.register_fn(
        "run_trial",
        move |layout: ScriptLayout, strategy: &str, prior: &str, steps: INT, seed: INT| {
            positional1(&layout.0, strategy, prior, steps, seed, default_alpha, 1)
        },
    );
    let positional2 = positional.clone();
    engine.register_fn(
        "run_trial",
        move |layout: ScriptLayout,
              strategy: &str,
              prior: &str,
              steps: INT,
              seed: INT,
              alpha: FLOAT| {
            positional2(&layout.0, strategy, prior, steps, seed, alpha, 1)
        },
    );
    let positional3 = positional.clone();
    engine.register_fn(
        "run_trial",
        move |layout: ScriptLayout,
              strategy: &str,
              prior: &str,
              steps: INT,
              seed: INT,
              alpha: FLOAT,
              parents: INT| {
            positional3(&layout.0, strategy, prior, steps, seed, alpha, parents)
        },
    );
    let host6 = host.clone();
    engine.register_fn("run_trial", move |layout: ScriptLayout, options: Map| {
        trial_summary(&layout.0, &spec_of(&layout.0, &options, &host6)?, &host6)
    });
    // Ever-open bookkeeping without a robot: the configuration with every joint closed.
    engine.register_fn("closed_config", |layout: ScriptLayout| {
        ScriptConfig::new(Config::CLOSED, layout.0.n_joints())
    });
}

/// Refuses `what` of a box of `got` joints where one of `n` joints is needed (a driver mixing
/// the beliefs, observations or layouts of two boxes).
fn same_box(call: &str, n: usize, what: &str, got: usize) -> ApiResult<()> {
    if n == got {
        return Ok(());
    }
    Err(api_error(format!(
        "{call}: {what} is of a box with {got} joints, and this needs one with {n}: are two \
         layouts mixed up?"
    )))
}

fn describe_observation(o: &mut ScriptObservation) -> String {
    let what = match (o.obs.perceived_locked, o.obs.failed_phase) {
        (_, Some(phase)) => format!("no observation ({phase} failed)"),
        (Some(true), None) => "locked".to_string(),
        (Some(false), None) => "free".to_string(),
        (None, None) => "no observation".to_string(),
    };
    format!(
        "Observation(joint {}, {what}, {} -> {})",
        o.obs.joint,
        o.obs.config_before.to_bits(o.n),
        o.obs.config_after.to_bits(o.n)
    )
}
