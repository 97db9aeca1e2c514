//! A validated plan loaded into a [`Sweep`]: its layouts read (globs matched), its robot
//! checked against them and the grants, its priors and strategies resolved with canonical
//! parameters, and the hash of every file it uses.

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use super::entries::SweepEntry;
use super::plan::{Planned, SweepPlan};
use super::{Sweep, SweepError, SweepLockbox, SweepPrior};
use crate::bridge::RobotGrants;
use crate::experiment::remote::SweepRobot;
use crate::experiment::spec::{Named, PolicySpec};
use crate::layout::Layout;
use crate::resolve::{self, ResolveError};
use crate::script::{is_script_path as is_script, Params, ScriptLimits};
use crate::strategy::Role;
use crate::toml_position::Locator;

/// How a sweep makes an entry's parameters canonical, with the entry's role.
type Canonical<'a> = dyn Fn(&SweepEntry) -> Result<(Params, Role), ResolveError> + 'a;

/// The sweep `plan` of the file `file` (its `text` hashed, relative paths from `base`), its
/// robot one of `robots`.
pub(super) fn load(
    plan: SweepPlan,
    (text, file, base): (&str, &str, &Path),
    robots: &RobotGrants,
    loc: &Locator<SweepError>,
) -> Result<Sweep, SweepError> {
    let invalid = |span: std::ops::Range<usize>, message: String| loc.error(span, message);
    let mut hasher = Sha256::new();
    hasher.update(text.as_bytes());
    let lockboxes = lockboxes(&plan, file, base, loc, &mut hasher)?;
    let robot = match &plan.robot {
        None => None,
        Some((address, timeout)) => {
            let timeout = timeout.as_ref().map(|t| (*t.get_ref(), t.span()));
            let robot = SweepRobot::check(address.get_ref(), timeout, &lockboxes).map_err(
                |(span, message)| invalid(span.unwrap_or_else(|| address.span()), message),
            )?;
            robot
                .check_granted(&lockboxes, robots)
                .map_err(|message| invalid(address.span(), message))?;
            Some(robot)
        }
    };
    let limits = plan.limits;
    let priors = resolved(&plan.priors, "priors", loc, &|p| {
        let params = resolve::canonical_prior_params(&p.spec, &p.params, &limits)?;
        Ok((params, Role::Strategy))
    })?;
    let strategies = resolved(&plan.strategies, "strategies", loc, &|s| {
        let (role, params) = resolve::canonical_policy(&s.spec, &s.params, &limits)?;
        Ok((params, role))
    })?;
    let priors: Vec<SweepPrior> = priors
        .into_iter()
        .flat_map(|(prior, _)| {
            plan.parents.iter().map(move |&parents| SweepPrior {
                prior: prior.clone(),
                parents,
            })
        })
        .collect();
    let strategies: Vec<PolicySpec> = strategies
        .into_iter()
        .map(|(named, role)| PolicySpec {
            spec: named.spec,
            params: named.params,
            role,
        })
        .collect();
    let scripts = priors.iter().map(|p| &p.prior.spec);
    hash_scripts(
        scripts.chain(strategies.iter().map(|s| &s.spec)),
        &limits,
        &mut hasher,
    );
    let trials = *plan.trials.get_ref();
    let combinations = lockboxes.len() * priors.len() * plan.models.len() * strategies.len();
    if combinations.checked_mul(trials).is_none() {
        return Err(invalid(
            plan.trials.span(),
            format!(
                "key `trials`: {trials} trials for each of {combinations} lockbox × prior × \
                 model × strategy combinations is more trials than can be counted; use fewer"
            ),
        ));
    }
    let hash = hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    Ok(Sweep {
        name: plan.name,
        description: plan.description,
        lockboxes,
        priors,
        strategies,
        models: plan.models,
        model_axis: plan.model_axis,
        trials,
        steps: plan.steps,
        seed: plan.seed,
        alpha: plan.alpha,
        beta: plan.beta,
        detection: plan.detection,
        limits,
        robot,
        hash,
    })
}

/// The layouts the `lockboxes` key names, globs expanded in sorted order, each once, their
/// files hashed.
fn lockboxes(
    plan: &SweepPlan,
    file: &str,
    base: &Path,
    loc: &Locator<SweepError>,
    hasher: &mut Sha256,
) -> Result<Vec<SweepLockbox>, SweepError> {
    let invalid = |span: std::ops::Range<usize>, message: String| loc.error(span, message);
    let mut lockboxes: Vec<SweepLockbox> = Vec::new();
    for entry in &plan.lockboxes {
        let pattern = base.join(entry.get_ref());
        let pattern_text = pattern.to_string_lossy().to_string();
        let mut matched: Vec<PathBuf> = glob::glob(&pattern_text)
            .map_err(|e| {
                invalid(
                    entry.span(),
                    format!(
                        "key `lockboxes`: {:?} is not a valid glob: {e}",
                        entry.get_ref()
                    ),
                )
            })?
            .filter_map(Result::ok)
            .collect();
        matched.sort();
        if matched.is_empty() {
            return Err(invalid(entry.span(), format!("key `lockboxes`: {:?} matches no file (paths are relative to the sweep file, here {})", entry.get_ref(), pattern_text)));
        }
        for found in matched {
            let shown = shown_path(&found);
            if lockboxes.iter().any(|l| l.path == shown) {
                continue;
            }
            let layout = Layout::load(&found).map_err(|error| SweepError::Layout {
                file: file.to_string(),
                line: loc.line_of(entry.span().start),
                error,
            })?;
            if let Some(other) = lockboxes.iter().find(|l| l.layout.name() == layout.name()) {
                return Err(invalid(entry.span(), format!("key `lockboxes`: {} and {} both have the name {:?}; layout names must be unique in a sweep", other.path, shown, layout.name())));
            }
            hasher.update(std::fs::read(&found).unwrap_or_default());
            lockboxes.push(SweepLockbox {
                path: shown,
                layout,
            });
        }
    }
    Ok(lockboxes)
}

/// The policies of the `key` list resolved: each script found, its parameters canonical (the
/// values the script runs with, so that `c = 2` and `c = 2.0` are one policy, one label and
/// one set of seeds), with its role; no label twice.
fn resolved(
    planned: &[Planned],
    key: &str,
    loc: &Locator<SweepError>,
    canonical: &Canonical,
) -> Result<Vec<(Named, Role)>, SweepError> {
    let invalid = |span: std::ops::Range<usize>, message: String| loc.error(span, message);
    let mut out: Vec<(Named, Role)> = Vec::new();
    for Planned { span, entry } in planned {
        if is_script(&entry.spec) && !Path::new(&entry.spec).is_file() {
            return Err(invalid(
                span.clone(),
                format!(
                    "key `{key}`: script {:?} not found (paths are relative to the sweep file)",
                    entry.spec
                ),
            ));
        }
        let (params, role) =
            canonical(entry).map_err(|e| invalid(span.clone(), format!("key `{key}`: {e}")))?;
        let named = Named {
            spec: entry.spec.clone(),
            params,
        };
        if out.iter().any(|(o, _)| o.label() == named.label()) {
            return Err(invalid(span.clone(), format!("key `{key}`: {:?} appears twice (or two scripts share the name; results tell policies apart by name)", named.label())));
        }
        out.push((named, role));
    }
    Ok(out)
}

/// Hashes every file of the script `specs` (each script and the modules it imports), once.
fn hash_scripts<'a>(
    specs: impl Iterator<Item = &'a String>,
    limits: &ScriptLimits,
    hasher: &mut Sha256,
) {
    let mut hashed: Vec<PathBuf> = Vec::new();
    for spec in specs.filter(|spec| is_script(spec)) {
        for file in crate::script::engine::script_files(Path::new(spec), limits).unwrap_or_default()
        {
            if !hashed.contains(&file) {
                hasher.update(std::fs::read(&file).unwrap_or_default());
                hashed.push(file);
            }
        }
    }
}

/// A layout path as results show it: the sweep file's folder joined to the path the file
/// wrote, with `.` and `..` folded lexically (`scripts/../lockboxes/robot.toml` →
/// `lockboxes/robot.toml`), as long as the folded path names the same file (a symbolic link
/// on the way can make them differ; then the path stays as joined).
fn shown_path(found: &Path) -> String {
    let folded = lockbox_results::paths::normalise_path(found);
    let same = match (folded.canonicalize(), found.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    let path = if same { folded.as_path() } else { found };
    path.to_string_lossy().to_string()
}
