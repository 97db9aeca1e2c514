//! The `models` key of a sweep file: the belief models to compare, an axis of the results.
//!
//! ```toml
//! models = [
//!   "exact",                                   # a preset
//!   "study",
//!   "exact+likelihood=pseudo",                 # a preset with switches set over it
//!   { preset = "study", set = { ties = "exact" }, label = "study-bit-ties" },
//! ]
//! ```
//!
//! A string is a preset followed by `+key=value` settings; its label (the results' `model`
//! column) is the string itself. A table names the preset, the settings and optionally a label
//! (by default `preset+key=value+…`, keys in name order).

use std::ops::Range;

use toml::Spanned;

use crate::belief::BeliefModel;

/// One belief model of a sweep, with the label its results carry.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepModel {
    /// Its label in results (the `model` column) and reports.
    pub label: String,
    /// The model.
    pub model: BeliefModel,
}

impl SweepModel {
    /// The default: docs/model.md's model, labelled `exact`.
    pub fn exact() -> SweepModel {
        SweepModel {
            label: "exact".into(),
            model: BeliefModel::EXACT,
        }
    }

    /// A model written `preset+key=value+…`.
    pub(crate) fn from_text(text: &str) -> Result<SweepModel, String> {
        let model = BeliefModel::from_written(text).map_err(|e| e.to_string())?;
        Ok(SweepModel {
            label: text.trim().to_string(),
            model,
        })
    }
}

/// The models of a sweep's `models` list; an error carries the span of the entry at fault.
pub(super) fn parse_models(
    list: &[Spanned<toml::Value>],
    span: Range<usize>,
) -> Result<Vec<SweepModel>, (Range<usize>, String)> {
    if list.is_empty() {
        return Err((
            span,
            "key `models`: name at least one belief model (the presets: exact, study), or \
             leave the key out for exact alone"
                .into(),
        ));
    }
    let mut models: Vec<SweepModel> = Vec::new();
    for entry in list {
        let fail = |message: String| (entry.span(), format!("key `models`: {message}"));
        let model = match entry.get_ref() {
            toml::Value::String(text) => SweepModel::from_text(text).map_err(fail)?,
            toml::Value::Table(table) => from_table(table).map_err(fail)?,
            other => {
                return Err(fail(format!(
                    "{other} is not a model; write a preset (\"study\"), a preset with settings \
                     (\"exact+likelihood=pseudo\") or a table {{ preset = \"exact\", set = {{ \
                     likelihood = \"pseudo\" }} }}"
                )))
            }
        };
        if models.iter().any(|m| m.label == model.label) {
            return Err(fail(format!(
                "{:?} appears twice; results tell models apart by label",
                model.label
            )));
        }
        models.push(model);
    }
    Ok(models)
}

fn from_table(table: &toml::value::Table) -> Result<SweepModel, String> {
    if let Some(key) = table
        .keys()
        .find(|k| !["preset", "set", "label"].contains(&k.as_str()))
    {
        return Err(format!(
            "unknown key {key:?} in a model table; it has `preset`, `set` and `label`"
        ));
    }
    let text = |key: &str| match table.get(key) {
        None => Ok(None),
        Some(toml::Value::String(s)) => Ok(Some(s.trim().to_string())),
        Some(other) => Err(format!("`{key}` must be a string, not {other}")),
    };
    let preset = text("preset")?.unwrap_or_else(|| "exact".into());
    let mut settings = Vec::new();
    match table.get("set") {
        None => {}
        Some(toml::Value::Table(set)) => {
            for (key, value) in set {
                let value = match value {
                    toml::Value::String(s) => s.clone(),
                    toml::Value::Float(x) => x.to_string(),
                    toml::Value::Integer(i) => i.to_string(),
                    other => return Err(format!("switch `{key}`: {other} is not a setting")),
                };
                settings.push(format!("{key}={value}"));
            }
        }
        Some(other) => {
            return Err(format!(
                "`set` must be a table such as {{ likelihood = \"pseudo\" }}, not {other}"
            ))
        }
    }
    let model = BeliefModel::parse(&preset, &settings).map_err(|e| e.to_string())?;
    let label = match text("label")? {
        Some(label) if label.is_empty() => return Err("`label` must not be empty".into()),
        Some(label) => label,
        None => std::iter::once(preset)
            .chain(settings)
            .collect::<Vec<_>>()
            .join("+"),
    };
    Ok(SweepModel { label, model })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::belief::model::Likelihood;

    fn parse(text: &str) -> Result<Vec<SweepModel>, String> {
        #[derive(serde::Deserialize)]
        struct Raw {
            models: Vec<Spanned<toml::Value>>,
        }
        let raw: Raw = toml::from_str(text).unwrap();
        parse_models(&raw.models, 0..0).map_err(|(_, m)| m)
    }

    #[test]
    fn strings_and_tables_give_labelled_models() {
        let models = parse(
            r#"models = ["exact", "exact+likelihood=pseudo", { preset = "study", set = { ties = "exact", alpha = 0.5 } }, { set = { untried = "infinite" }, label = "inf" }]"#,
        )
        .unwrap();
        let labels: Vec<&str> = models.iter().map(|m| m.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "exact",
                "exact+likelihood=pseudo",
                "study+alpha=0.5+ties=exact",
                "inf"
            ]
        );
        assert_eq!(models[0].model, BeliefModel::EXACT);
        assert_eq!(models[1].model.likelihood, Likelihood::Pseudo);
        assert_eq!(models[2].model.alpha, Some(0.5));
    }

    #[test]
    fn errors_name_the_key_and_what_is_allowed() {
        let e = parse(r#"models = ["exact+likelihood=fast"]"#).unwrap_err();
        assert!(e.contains("key `models`") && e.contains("pseudo"), "{e}");
        let e = parse(r#"models = ["paper"]"#).unwrap_err();
        assert!(e.contains("exact, study"), "{e}");
        let e = parse(r#"models = ["study", "study"]"#).unwrap_err();
        assert!(e.contains("twice"), "{e}");
        let e = parse(r#"models = [{ preset = "study", sett = {} }]"#).unwrap_err();
        assert!(e.contains("sett"), "{e}");
        let e = parse(r#"models = []"#).unwrap_err();
        assert!(e.contains("at least one"), "{e}");
    }
}
