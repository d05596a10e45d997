//! The `domain = "finite"` task file: schema and validation.

use crate::explicit::{FiniteAction, FiniteSensor, FiniteTask, Odds};
use crate::ranges;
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
type Numbers = Spanned<Vec<Spanned<f64>>>;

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
    prior: Option<Spanned<BTreeMap<Name, Spanned<f64>>>>,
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
    probabilities: Option<Spanned<BTreeMap<Name, Numbers>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SensorDef {
    name: Name,
    readings: Names,
    consistent: Spanned<BTreeMap<Name, Names>>,
    probabilities: Option<Spanned<BTreeMap<Name, Numbers>>>,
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
    let mut odds = Odds {
        prior: parse_prior(src, &states, &initial, &sec)?,
        ..Odds::default()
    };
    if sec.prior.is_none() {
        odds.defaults.push(format!(
            "prior: uniform over the {} initial states",
            initial.len()
        ));
    }
    let mut actions = Vec::new();
    for a in &sec.action {
        unique(&a.name, "action")?;
        let action = parse_action(src, &states, a)?;
        let (p, default) = outcome_odds(src, &states, &a.name, &a.effect, &a.probabilities, &action.effect)?;
        odds.actions.push(p);
        odds.defaults.extend(default);
        actions.push(action);
    }
    let mut sensors = Vec::new();
    for d in &sec.sensor {
        unique(&d.name, "sensor")?;
        let sensor = parse_sensor(src, &states, &sec.states, d)?;
        let readings: HashMap<String, usize> = sensor
            .readings
            .iter()
            .enumerate()
            .map(|(i, r)| (r.clone(), i))
            .collect();
        let (p, default) = reading_odds(src, &states, &readings, d, &sensor.consistent)?;
        odds.sensors.push(p);
        odds.defaults.extend(default);
        sensors.push(sensor);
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
        odds,
    })
}

/// The prior over `initial` (sorted), or empty (uniform) when none is given.
fn parse_prior(
    src: &Source,
    states: &HashMap<String, usize>,
    initial: &[usize],
    sec: &Section,
) -> Result<Vec<f64>, TaskError> {
    let Some(prior) = &sec.prior else {
        return Ok(Vec::new());
    };
    let mut p = vec![None; initial.len()];
    for (name, v) in prior.get_ref() {
        let k = states
            .get(name.get_ref())
            .and_then(|s| initial.iter().position(|i| i == s))
            .ok_or_else(|| {
                src.error(
                    name.span(),
                    format!(
                        "finite.prior: \"{}\" is not an initial state; the prior is over finite.initial",
                        name.get_ref()
                    ),
                )
            })?;
        p[k] = Some(ranges::PRIOR.check(src, v)?);
    }
    let p = p
        .into_iter()
        .enumerate()
        .map(|(k, v)| {
            v.ok_or_else(|| {
                let name = states.iter().find(|(_, i)| **i == initial[k]).map(|(n, _)| n);
                src.error(
                    prior.span(),
                    format!(
                        "finite.prior gives no probability for the initial state \"{}\"",
                        name.map_or("?", |n| n.as_str())
                    ),
                )
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    sums_to_one(src, prior.span(), "finite.prior", &p)?;
    Ok(p)
}

/// Probabilities must add up to 1 within this.
pub const SUM_TOLERANCE: f64 = 1e-9;

fn sums_to_one(
    src: &Source,
    span: std::ops::Range<usize>,
    what: &str,
    p: &[f64],
) -> Result<(), TaskError> {
    let sum: f64 = p.iter().sum();
    if (sum - 1.0).abs() > SUM_TOLERANCE {
        return Err(src.error(
            span,
            format!("{what}: the probabilities add up to {sum}, not 1"),
        ));
    }
    Ok(())
}

/// One distribution given for a state: the values in the file's order of
/// `listed` (indexes of outcomes), checked, and put in the order of
/// `sorted`.
fn distribution(
    src: &Source,
    range: &ranges::Range,
    what: &str,
    values: &Numbers,
    listed: &[usize],
    sorted: &[usize],
) -> Result<Vec<f64>, TaskError> {
    let v = values.get_ref();
    if v.len() != listed.len() {
        return Err(src.error(
            values.span(),
            format!(
                "{what}: {} probabilities for {} listed outcomes; give one per outcome, in order",
                v.len(),
                listed.len()
            ),
        ));
    }
    let mut p = vec![0.0; sorted.len()];
    for (x, value) in listed.iter().zip(v) {
        let k = sorted.iter().position(|s| s == x).unwrap_or(0);
        p[k] = range.check(src, value)?;
    }
    sums_to_one(src, values.span(), what, &p)?;
    Ok(p)
}

/// The indexes of `names` in `index`, in the file's order (names already
/// resolved once, so all known).
fn listed(index: &HashMap<String, usize>, names: &Names) -> Vec<usize> {
    names
        .get_ref()
        .iter()
        .filter_map(|n| index.get(n.get_ref()).copied())
        .collect()
}

/// A state named in a `probabilities` table, by index.
fn state_of(
    src: &Source,
    states: &HashMap<String, usize>,
    owner: &Name,
    name: &Name,
) -> Result<usize, TaskError> {
    states.get(name.get_ref()).copied().ok_or_else(|| {
        src.error(
            name.span(),
            format!(
                "unknown state \"{}\" in the probabilities of {}",
                name.get_ref(),
                owner.get_ref()
            ),
        )
    })
}

/// The names of the states in `xs`, for a default's note.
fn state_list(states: &HashMap<String, usize>, xs: &[usize]) -> String {
    let mut names: Vec<(&usize, &String)> = states.iter().map(|(n, i)| (i, n)).collect();
    names.sort();
    xs.iter()
        .filter_map(|x| names.get(*x).map(|(_, n)| n.as_str()))
        .collect::<Vec<_>>()
        .join(", ")
}

/// An action's outcome probabilities (`effect` as resolved, sorted), and
/// the note for its states left uniform.
fn outcome_odds(
    src: &Source,
    states: &HashMap<String, usize>,
    name: &Name,
    effect_def: &Spanned<BTreeMap<Name, Names>>,
    given: &Option<Spanned<BTreeMap<Name, Numbers>>>,
    effect: &[Vec<usize>],
) -> Result<(Vec<Vec<f64>>, Option<String>), TaskError> {
    let mut p: Vec<Vec<f64>> = vec![Vec::new(); effect.len()];
    if let Some(given) = given {
        for (state, values) in given.get_ref() {
            let x = state_of(src, states, name, state)?;
            let listed = effect_def
                .get_ref()
                .iter()
                .find(|(s, _)| s.get_ref() == state.get_ref())
                .map_or_else(|| vec![x], |(_, t)| listed(states, t));
            let what = format!("the probabilities of {} in {}", name.get_ref(), state.get_ref());
            p[x] = distribution(src, &ranges::ACTION_PROBABILITY, &what, values, &listed, &effect[x])?;
        }
    }
    let uniform: Vec<usize> = (0..effect.len())
        .filter(|x| effect[*x].len() > 1 && p[*x].is_empty())
        .collect();
    let note = (!uniform.is_empty()).then(|| {
        format!(
            "{}: uniform over the listed outcomes in {}",
            name.get_ref(),
            state_list(states, &uniform)
        )
    });
    Ok((p, note))
}

/// A sensor's reading probabilities, as [`outcome_odds`].
fn reading_odds(
    src: &Source,
    states: &HashMap<String, usize>,
    readings: &HashMap<String, usize>,
    d: &SensorDef,
    consistent: &[Vec<usize>],
) -> Result<(Vec<Vec<f64>>, Option<String>), TaskError> {
    let mut p: Vec<Vec<f64>> = vec![Vec::new(); consistent.len()];
    if let Some(given) = &d.probabilities {
        for (state, values) in given.get_ref() {
            let x = state_of(src, states, &d.name, state)?;
            let listed = d
                .consistent
                .get_ref()
                .iter()
                .find(|(s, _)| s.get_ref() == state.get_ref())
                .map_or_else(Vec::new, |(_, r)| listed(readings, r));
            let what = format!("the probabilities of {} in {}", d.name.get_ref(), state.get_ref());
            p[x] = distribution(src, &ranges::SENSOR_PROBABILITY, &what, values, &listed, &consistent[x])?;
        }
    }
    let uniform: Vec<usize> = (0..consistent.len())
        .filter(|x| consistent[*x].len() > 1 && p[*x].is_empty())
        .collect();
    let note = (!uniform.is_empty()).then(|| {
        format!(
            "{}: uniform over the consistent readings in {}",
            d.name.get_ref(),
            state_list(states, &uniform)
        )
    });
    Ok((p, note))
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
