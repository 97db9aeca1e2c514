//! The semantic checks that turn a parsed file into a valid [`Layout`].
//!
//! Every check names the key, its line and the fix; the first problem found is reported.

use std::collections::HashMap;

use toml::Spanned;

use super::error::{LayoutError, Locator};
use super::model::{Joint, LockRule, Noise, PhaseFailures};
use super::raw::{RawFailures, RawJoint, RawLayout, RawNoise, RawPosition, RawRule};
use super::Layout;
use crate::config::{BELIEF_BYTES_PER_JOINT_SQUARED, BELIEF_MEMORY_BUDGET, MAX_JOINTS};
use crate::location::Location;
use crate::robot::{JointInfo, JointKind, Limit};

/// Checks `raw` and builds the layout; `loc` places errors in the source text.
pub(super) fn build(raw: RawLayout, loc: &Locator) -> Result<Layout, LayoutError> {
    check_name(loc, &raw.name, "layout `name`", "my-box-4")?;
    let family = match &raw.family {
        Some(family) => {
            check_name(loc, family, "`family`", "serial")?;
            family.get_ref().clone()
        }
        None => default_family(raw.name.get_ref()),
    };

    let joints = build_joints(loc, &raw.joint)?;
    let names: Vec<&str> = joints.iter().map(|j| j.info.name.as_str()).collect();
    let mut rules = raw
        .rule
        .iter()
        .map(|rule| build_rule(loc, rule, &joints, &names))
        .collect::<Result<Vec<_>, _>>()?;
    assign_groups(loc, &mut rules, &raw.rule, &names)?;
    for (rule, raw_rule) in rules.iter().zip(&raw.rule) {
        check_start_agrees(loc, rule, raw_rule, &joints)?;
    }
    let goals = build_goals(loc, raw.goals.as_ref(), &names)?;
    let noise = build_noise(loc, &raw.noise)?;

    Ok(Layout {
        name: raw.name.into_inner(),
        family,
        description: raw.description,
        joints,
        rules,
        goals,
        noise,
    })
}

/// Refuses a start at which the simulator and the ground truth would disagree about `rule`.
///
/// The simulator reads the locker's real position; the belief, the metrics and bounds see each
/// joint at its nearest limit. Both agree once the locker has moved (it then sits at a limit),
/// and at the start only if the rule covers the locker's initial position exactly when it covers
/// the limit that position is nearest to.
fn check_start_agrees(
    loc: &Locator,
    rule: &LockRule,
    raw: &Spanned<RawRule>,
    joints: &[Joint],
) -> Result<(), LayoutError> {
    let locker = &joints[rule.locker];
    let q = locker.initial;
    let nearest = if locker.info.is_open_at(q) {
        locker.info.open_limit()
    } else {
        locker.info.closed_limit()
    };
    if rule.covers(q) == rule.covers(nearest) {
        return Ok(());
    }
    let (a, b) = rule.interval;
    let (held, seen) = if rule.covers(q) {
        ("holds", "does not cover")
    } else {
        ("does not hold", "covers")
    };
    Err(loc.error(
        raw.span(),
        format!(
            "lock rule on \"{}\": its locker \"{}\" starts at {q}, where the rule (interval \
             [{a}, {b}]) {held} the target, but the start counts as the locker's nearest limit \
             {nearest}, which the interval {seen}; the simulator and the ground truth would \
             disagree. Start \"{}\" at a limit (initial = \"closed\" or \"open\"), or move the \
             interval's end past {q} so that both sides agree",
            joints[rule.target].info.name, locker.info.name, locker.info.name
        ),
    ))
}

/// The family a name belongs to: the name up to the first `-` followed by a digit
/// (`serial-5-opened-one` → `serial`), or the whole name.
pub(super) fn default_family(name: &str) -> String {
    let bytes = name.as_bytes();
    for (i, pair) in bytes.windows(2).enumerate() {
        if pair[0] == b'-' && pair[1].is_ascii_digit() && i > 0 {
            return name[..i].to_string();
        }
    }
    name.to_string()
}

fn build_joints(loc: &Locator, raw: &[Spanned<RawJoint>]) -> Result<Vec<Joint>, LayoutError> {
    if raw.is_empty() {
        return Err(loc.error(
            0..0,
            "the layout defines no joints; add at least one [[joint]] table \
             with `name`, `kind`, `location` and `range`",
        ));
    }
    if raw.len() > MAX_JOINTS {
        return Err(loc.error(
            raw[MAX_JOINTS].span(),
            format!(
                "the layout defines {} joints; a trial's belief over them would take {:.1} GiB \
                 ({BELIEF_BYTES_PER_JOINT_SQUARED} bytes × joints²), more than the {} GiB it may \
                 use, which holds at most {MAX_JOINTS} joints; remove joints",
                raw.len(),
                (BELIEF_BYTES_PER_JOINT_SQUARED * raw.len() * raw.len()) as f64
                    / (1u64 << 30) as f64,
                BELIEF_MEMORY_BUDGET >> 30
            ),
        ));
    }
    let mut first_line: HashMap<&str, usize> = HashMap::new();
    let mut joints = Vec::with_capacity(raw.len());
    for joint in raw {
        let joint = joint.get_ref();
        let name = joint.name.get_ref();
        check_name(loc, &joint.name, "joint `name`", "door1")?;
        if let Some(line) = first_line.get(name.as_str()) {
            return Err(loc.error(
                joint.name.span(),
                format!(
                    "joint `name` \"{name}\" is used twice (first at line {line}); \
                     give each joint its own name"
                ),
            ));
        }
        first_line.insert(name, loc.line_of(joint.name.span().start));
        let built = build_joint(loc, joint)?;
        let (first, dims) = (&raw[0], built.info.location.dimensions());
        if let Some(other) = joints.first().map(|j: &Joint| j.info.location.dimensions()) {
            if other != dims {
                return Err(loc.error(
                    joint.location.span(),
                    format!(
                        "joint \"{name}\": `location` has {dims} coordinates but joint \"{}\" \
                         has {other}; give every joint [x, y], or every joint [x, y, z]",
                        first.get_ref().name.get_ref()
                    ),
                ));
            }
        }
        joints.push(built);
    }
    Ok(joints)
}

fn build_joint(loc: &Locator, raw: &RawJoint) -> Result<Joint, LayoutError> {
    let name = raw.name.get_ref();
    let location = location(loc, &raw.location, name)?;
    let (lo, hi) = pair(
        loc,
        &raw.range,
        &format!("joint \"{name}\": `range`"),
        "[lo, hi]",
    )?;
    if lo >= hi {
        return Err(loc.error(
            raw.range.span(),
            format!(
                "joint \"{name}\": `range` [{lo}, {hi}] is empty or reversed; \
                 write range = [lo, hi] with lo < hi"
            ),
        ));
    }
    let kind = match raw.kind.get_ref().as_str() {
        "revolute" => JointKind::Revolute,
        "prismatic" => JointKind::Prismatic,
        other => {
            return Err(loc.error(
                raw.kind.span(),
                format!(
                    "joint \"{name}\": `kind` \"{other}\" is not a joint kind; \
                     use \"revolute\" or \"prismatic\""
                ),
            ))
        }
    };
    let open = match raw.open.as_ref().map(|s| (s.get_ref().as_str(), s.span())) {
        None | Some(("hi", _)) => Limit::Hi,
        Some(("lo", _)) => Limit::Lo,
        Some((other, span)) => {
            return Err(loc.error(
                span,
                format!(
                    "joint \"{name}\": `open` \"{other}\" is not a limit; use \"lo\" or \"hi\""
                ),
            ))
        }
    };
    let info = JointInfo {
        name: name.clone(),
        kind,
        location,
        limits: (lo, hi),
        open,
    };
    let initial = match raw.initial.as_ref().map(|s| (s.get_ref(), s.span())) {
        None | Some((RawPosition::Closed, _)) => info.closed_limit(),
        Some((RawPosition::Open, _)) => info.open_limit(),
        Some((RawPosition::At(q), span)) => {
            let q = *q;
            if !q.is_finite() || q < lo || q > hi {
                return Err(loc.error(
                    span,
                    format!(
                        "joint \"{name}\": `initial` {q} is outside its range [{lo}, {hi}]; \
                         give a position within the range, \"closed\" or \"open\""
                    ),
                ));
            }
            q
        }
    };
    Ok(Joint { info, initial })
}

/// A joint's `location`: two or three finite coordinates.
fn location(loc: &Locator, raw: &Spanned<Vec<f64>>, name: &str) -> Result<Location, LayoutError> {
    let key = format!("joint \"{name}\": `location`");
    let numbers = raw.get_ref();
    if let Some(bad) = numbers.iter().find(|x| !x.is_finite()) {
        return Err(loc.error(
            raw.span(),
            format!("{key} contains {bad}; use finite numbers, as [x, y] or [x, y, z]"),
        ));
    }
    Location::from_coordinates(numbers).ok_or_else(|| {
        loc.error(
            raw.span(),
            format!(
                "{key} has {} numbers; write it as [x, y] (on a face) or [x, y, z] (in space)",
                numbers.len()
            ),
        )
    })
}

fn build_rule(
    loc: &Locator,
    raw: &Spanned<RawRule>,
    joints: &[Joint],
    names: &[&str],
) -> Result<LockRule, LayoutError> {
    let rule = raw.get_ref();
    let locker = joint_named(loc, &rule.locker, "lock rule `locker`", names)?;
    let target = joint_named(loc, &rule.target, "lock rule `target`", names)?;
    let (a, b) = pair(loc, &rule.interval, "lock rule `interval`", "[a, b]")?;
    let (lo, hi) = joints[locker].info.limits;
    let locker_name = names[locker];
    if a > b {
        return Err(loc.error(
            rule.interval.span(),
            format!(
                "lock rule `interval` [{a}, {b}] is reversed; write interval = [a, b] with a ≤ b"
            ),
        ));
    }
    if a < lo || b > hi {
        return Err(loc.error(
            rule.interval.span(),
            format!(
                "lock rule `interval` [{a}, {b}] lies outside the range [{lo}, {hi}] of its \
                 locker \"{locker_name}\"; keep both ends within [{lo}, {hi}]"
            ),
        ));
    }
    let probability = probability(loc, rule.probability.as_ref(), "lock rule `probability`")?;
    let block_at = match &rule.block_at {
        None => None,
        Some(spanned) => {
            let q = *spanned.get_ref();
            let (lo, hi) = joints[target].info.limits;
            // A block at a limit would be either no block or a full one: keep it inside, so
            // that an engaged rule always stops its target short of the other limit.
            if !q.is_finite() || q <= lo || q >= hi {
                return Err(loc.error(
                    spanned.span(),
                    format!(
                        "lock rule `block_at` {q} is not strictly inside the range [{lo}, {hi}] \
                         of its target \"{}\"; give a position between the limits, or leave \
                         `block_at` out to block the whole range",
                        names[target]
                    ),
                ));
            }
            Some(q)
        }
    };
    Ok(LockRule {
        locker,
        target,
        interval: (a, b),
        probability,
        block_at,
        group: None,
    })
}

/// Gives each grouped rule its group: the rules of one target that name the same `group` lock
/// it only together. A group needs two rules or more, and its rules block the whole range.
fn assign_groups(
    loc: &Locator,
    rules: &mut [LockRule],
    raw: &[Spanned<RawRule>],
    names: &[&str],
) -> Result<(), LayoutError> {
    let mut groups: Vec<(usize, &str)> = Vec::new();
    for (rule, raw_rule) in rules.iter_mut().zip(raw) {
        let Some(group) = &raw_rule.get_ref().group else {
            continue;
        };
        let name = group.get_ref().as_str();
        if name.trim().is_empty() {
            return Err(loc.error(
                group.span(),
                "lock rule `group` is empty; name the group, e.g. group = \"either\"",
            ));
        }
        if raw_rule.get_ref().block_at.is_some() {
            return Err(loc.error(
                group.span(),
                format!(
                    "lock rule `group` {name:?} on a rule with `block_at`: a group holds its \
                     target only while all its rules engage, which a partial block cannot say; \
                     remove `block_at` or `group`"
                ),
            ));
        }
        let key = (rule.target, name);
        let id = match groups.iter().position(|g| *g == key) {
            Some(id) => id,
            None => {
                groups.push(key);
                groups.len() - 1
            }
        };
        rule.group = Some(id);
    }
    for (id, &(target, name)) in groups.iter().enumerate() {
        let members = rules.iter().filter(|r| r.group == Some(id)).count();
        if members < 2 {
            let at = rules.iter().position(|r| r.group == Some(id)).unwrap_or(0);
            let span = raw[at].get_ref().group.as_ref().map_or(0..0, |g| g.span());
            return Err(loc.error(
                span,
                format!(
                    "lock rule `group` {name:?} on \"{}\" has one rule; a group locks its target \
                     only while every one of its rules engages, so give it a second rule on \
                     \"{}\" or remove `group`",
                    names[target], names[target]
                ),
            ));
        }
    }
    Ok(())
}

fn build_goals(
    loc: &Locator,
    raw: Option<&Spanned<Vec<Spanned<String>>>>,
    names: &[&str],
) -> Result<Vec<usize>, LayoutError> {
    let Some(raw) = raw else {
        return Ok(vec![names.len() - 1]);
    };
    if raw.get_ref().is_empty() {
        return Err(loc.error(
            raw.span(),
            "`goals` is empty; name at least one joint, or leave `goals` out to make the last \
             joint the goal",
        ));
    }
    let mut goals = Vec::new();
    for goal in raw.get_ref() {
        let index = joint_named(loc, goal, "`goals`", names)?;
        if goals.contains(&index) {
            return Err(loc.error(
                goal.span(),
                format!(
                    "`goals` lists joint \"{}\" twice; name each goal once",
                    names[index]
                ),
            ));
        }
        goals.push(index);
    }
    Ok(goals)
}

fn build_noise(loc: &Locator, raw: &RawNoise) -> Result<Noise, LayoutError> {
    let RawFailures {
        approach,
        grasp,
        actuate,
        release,
        retract,
    } = &raw.failure;
    let rate = |value: &Option<Spanned<f64>>, key: &str| -> Result<f64, LayoutError> {
        Ok(match value {
            None => 0.0,
            Some(_) => probability(loc, value.as_ref(), key)?,
        })
    };
    Ok(Noise {
        false_locked: rate(&raw.false_locked, "noise `false_locked`")?,
        false_free: rate(&raw.false_free, "noise `false_free`")?,
        failure: PhaseFailures {
            approach: rate(approach, "noise.failure `approach`")?,
            grasp: rate(grasp, "noise.failure `grasp`")?,
            actuate: rate(actuate, "noise.failure `actuate`")?,
            release: rate(release, "noise.failure `release`")?,
            retract: rate(retract, "noise.failure `retract`")?,
        },
    })
}

/// A probability in `[0, 1]`; 1 when absent.
fn probability(loc: &Locator, value: Option<&Spanned<f64>>, key: &str) -> Result<f64, LayoutError> {
    let Some(value) = value else {
        return Ok(1.0);
    };
    let p = *value.get_ref();
    if !(0.0..=1.0).contains(&p) {
        return Err(loc.error(
            value.span(),
            format!("{key} {p} is not a probability; use a number from 0 to 1"),
        ));
    }
    Ok(p)
}

/// Two finite numbers, e.g. `[lo, hi]`.
fn pair(
    loc: &Locator,
    value: &Spanned<Vec<f64>>,
    key: &str,
    shape: &str,
) -> Result<(f64, f64), LayoutError> {
    let numbers = value.get_ref();
    if numbers.len() != 2 {
        return Err(loc.error(
            value.span(),
            format!("{key} has {} numbers; write it as {shape}", numbers.len()),
        ));
    }
    if let Some(bad) = numbers.iter().find(|x| !x.is_finite()) {
        return Err(loc.error(
            value.span(),
            format!("{key} contains {bad}; use finite numbers, as {shape}"),
        ));
    }
    Ok((numbers[0], numbers[1]))
}

/// The index of the joint a rule or goal names.
fn joint_named(
    loc: &Locator,
    name: &Spanned<String>,
    key: &str,
    names: &[&str],
) -> Result<usize, LayoutError> {
    names
        .iter()
        .position(|n| n == name.get_ref())
        .ok_or_else(|| {
            loc.error(
                name.span(),
                format!(
                    "{key} names joint \"{}\", which the layout does not define; use one of: {}",
                    name.get_ref(),
                    names.join(", ")
                ),
            )
        })
}

/// Names are letters, digits, `_`, `-` and `.`, and not only digits (a number on the command
/// line means a joint index).
/// Checks a layout, family or joint name; `example` is a valid name of that kind for the message.
fn check_name(
    loc: &Locator,
    name: &Spanned<String>,
    key: &str,
    example: &str,
) -> Result<(), LayoutError> {
    let text = name.get_ref();
    let allowed = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.');
    let problem = if text.is_empty() {
        Some("is empty")
    } else if !text.chars().all(allowed) {
        Some("has characters other than letters, digits, `_`, `-` and `.`")
    } else if text.chars().all(|c| c.is_ascii_digit()) {
        Some("is only digits, which would read as an index")
    } else {
        None
    };
    match problem {
        None => Ok(()),
        Some(problem) => Err(loc.error(
            name.span(),
            format!(
                "{key} \"{text}\" {problem}; use letters, digits, `_`, `-` and `.`, e.g. \"{example}\""
            ),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::default_family;

    #[test]
    fn family_is_the_name_before_the_size() {
        assert_eq!(default_family("serial-5-opened-one"), "serial");
        assert_eq!(default_family("my-box-3"), "my-box");
        assert_eq!(default_family("robot"), "robot");
        assert_eq!(default_family("box-a"), "box-a");
        assert_eq!(default_family("-3"), "-3");
    }
}
