//! The `domain = "finite"` task file: schema and validation.

use crate::explicit::{FiniteAction, FiniteSensor, FiniteTask};
use crate::source::{Source, TaskError};
use serde::Deserialize;
use std::collections::{BTreeMap, HashMap};
use toml::Spanned;

/// Readings per sensor: the table's branch count is a byte.
pub const MAX_READINGS: usize = 255;
/// Actions and sensors per task: the table's record indexes are 14 bits.
pub const MAX_MOVES: usize = 0x3FFF;
/// States per task; beliefs are bitsets, so this only bounds memory.
pub const MAX_STATES: usize = 1 << 16;

type Name = Spanned<String>;
type Names = Spanned<Vec<Name>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[allow(dead_code)]
    domain: String,
    name: Name,
    finite: Spanned<Section>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Section {
    states: Names,
    initial: Names,
    goals: Spanned<Vec<Names>>,
    #[serde(default)]
    action: Vec<ActionDef>,
    #[serde(default)]
    sensor: Vec<SensorDef>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ActionDef {
    name: Name,
    effect: Spanned<BTreeMap<Name, Names>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorDef {
    name: Name,
    readings: Names,
    consistent: Spanned<BTreeMap<Name, Names>>,
}

/// Interns names, rejecting empty lists and duplicates.
fn index_names(
    src: &Source,
    what: &str,
    names: &Names,
) -> Result<HashMap<String, usize>, TaskError> {
    if names.get_ref().is_empty() {
        return Err(src.error(names.span(), format!("{what} must not be empty")));
    }
    let mut map = HashMap::new();
    for (i, n) in names.get_ref().iter().enumerate() {
        if n.get_ref().is_empty() {
            return Err(src.error(n.span(), format!("{what}: a name must not be empty")));
        }
        if map.insert(n.get_ref().clone(), i).is_some() {
            return Err(src.error(
                n.span(),
                format!("duplicate name \"{}\" in {what}", n.get_ref()),
            ));
        }
    }
    Ok(map)
}

/// Resolves a non-empty list of names with no repeats.
fn resolve(
    src: &Source,
    what: &str,
    kind: &str,
    index: &HashMap<String, usize>,
    names: &Names,
) -> Result<Vec<usize>, TaskError> {
    if names.get_ref().is_empty() {
        return Err(src.error(names.span(), format!("{what} must not be empty")));
    }
    let mut out = Vec::new();
    for n in names.get_ref() {
        let Some(&i) = index.get(n.get_ref()) else {
            return Err(src.error(
                n.span(),
                format!("unknown {kind} \"{}\" in {what}", n.get_ref()),
            ));
        };
        if out.contains(&i) {
            return Err(src.error(
                n.span(),
                format!("{kind} \"{}\" listed twice in {what}", n.get_ref()),
            ));
        }
        out.push(i);
    }
    out.sort_unstable();
    Ok(out)
}

pub fn parse(src: &Source) -> Result<FiniteTask, TaskError> {
    let file: File = src.parse()?;
    let sec_span = file.finite.span();
    let sec = file.finite.into_inner();
    let states = index_names(src, "finite.states", &sec.states)?;
    if states.len() > MAX_STATES {
        return Err(src.error(
            sec.states.span(),
            format!(
                "{} states; at most {MAX_STATES} are supported",
                states.len()
            ),
        ));
    }
    let initial = resolve(src, "finite.initial", "state", &states, &sec.initial)?;
    if sec.goals.get_ref().is_empty() {
        return Err(src.error(
            sec.goals.span(),
            "finite.goals must list at least one goal set",
        ));
    }
    let goals = sec
        .goals
        .get_ref()
        .iter()
        .map(|g| resolve(src, "a goal set", "state", &states, g))
        .collect::<Result<Vec<_>, _>>()?;
    if sec.action.len() > MAX_MOVES || sec.sensor.len() > MAX_MOVES {
        return Err(src.error(
            sec_span,
            format!("at most {MAX_MOVES} actions and {MAX_MOVES} sensors are supported"),
        ));
    }
    let mut names: HashMap<String, &'static str> = HashMap::new();
    let mut unique = |n: &Name, what: &'static str| match names.insert(n.get_ref().clone(), what) {
        Some(prev) => Err(src.error(
            n.span(),
            format!(
                "duplicate name \"{}\": already used by an {prev}",
                n.get_ref()
            ),
        )),
        None if n.get_ref().is_empty() => {
            Err(src.error(n.span(), format!("{what} name must not be empty")))
        }
        None => Ok(()),
    };
    let mut actions = Vec::new();
    for a in &sec.action {
        unique(&a.name, "action")?;
        actions.push(parse_action(src, &states, a)?);
    }
    let mut sensors = Vec::new();
    for d in &sec.sensor {
        unique(&d.name, "sensor")?;
        sensors.push(parse_sensor(src, &states, &sec.states, d)?);
    }
    Ok(FiniteTask {
        name: file.name.into_inner(),
        states: sec
            .states
            .get_ref()
            .iter()
            .map(|s| s.get_ref().clone())
            .collect(),
        initial,
        goals,
        actions,
        sensors,
    })
}

/// An action: a state it does not name stays where it is.
fn parse_action(
    src: &Source,
    states: &HashMap<String, usize>,
    a: &ActionDef,
) -> Result<FiniteAction, TaskError> {
    let mut effect: Vec<Vec<usize>> = (0..states.len()).map(|s| vec![s]).collect();
    for (state, targets) in a.effect.get_ref() {
        let Some(&s) = states.get(state.get_ref()) else {
            return Err(src.error(
                state.span(),
                format!(
                    "unknown state \"{}\" in the effect of {}",
                    state.get_ref(),
                    a.name.get_ref()
                ),
            ));
        };
        let what = format!("the effect of {} on {}", a.name.get_ref(), state.get_ref());
        effect[s] = resolve(src, &what, "state", states, targets)?;
    }
    Ok(FiniteAction {
        name: a.name.get_ref().clone(),
        effect,
    })
}

/// A sensor: every state (named in `state_names`) needs a consistent reading.
fn parse_sensor(
    src: &Source,
    states: &HashMap<String, usize>,
    state_names: &Names,
    d: &SensorDef,
) -> Result<FiniteSensor, TaskError> {
    let what = format!("the readings of {}", d.name.get_ref());
    let readings = index_names(src, &what, &d.readings)?;
    if readings.len() > MAX_READINGS {
        return Err(src.error(
            d.readings.span(),
            format!(
                "{} readings; at most {MAX_READINGS} are supported",
                readings.len()
            ),
        ));
    }
    let mut consistent: Vec<Option<Vec<usize>>> = vec![None; states.len()];
    for (state, rs) in d.consistent.get_ref() {
        let Some(&s) = states.get(state.get_ref()) else {
            return Err(src.error(
                state.span(),
                format!(
                    "unknown state \"{}\" in {}.consistent",
                    state.get_ref(),
                    d.name.get_ref()
                ),
            ));
        };
        let what = format!("{}.consistent for {}", d.name.get_ref(), state.get_ref());
        if rs.get_ref().is_empty() {
            return Err(src.error(
                rs.span(),
                format!(
                    "state {} has no consistent reading for sensor {}",
                    state.get_ref(),
                    d.name.get_ref()
                ),
            ));
        }
        consistent[s] = Some(resolve(src, &what, "reading", &readings, rs)?);
    }
    let consistent = consistent
        .into_iter()
        .enumerate()
        .map(|(s, c)| {
            c.ok_or_else(|| {
                let state = &state_names.get_ref()[s];
                src.error(
                    d.consistent.span(),
                    format!(
                        "state {} has no consistent reading for sensor {}: every state needs one",
                        state.get_ref(),
                        d.name.get_ref()
                    ),
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(FiniteSensor {
        name: d.name.get_ref().clone(),
        readings: d
            .readings
            .get_ref()
            .iter()
            .map(|r| r.get_ref().clone())
            .collect(),
        consistent,
    })
}
