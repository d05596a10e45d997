//! From a domain to a table: search, encode, summarise.

use crate::chance::Chance;
use crate::encode::{self, EncodeError};
use crate::failure::explain_failure;
use crate::game::{Domain, Game};
use crate::objective::Objective;
use crate::search::{self, Options, SearchError, Stats, Strategy};
use crate::stochastic;
use gwn_runtime::table::{Objective as TableObjective, Promise};
use gwn_runtime::DomainKind;
use serde::Serialize;
use std::time::Instant;

/// The `--json` summary of `gwn plan`. Field names are a contract.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub task: String,
    pub domain: &'static str,
    pub solvable: bool,
    pub worst_case_steps: Option<u32>,
    /// The search's counts, in line (`subsumed` as `subsumed_actions`).
    #[serde(flatten)]
    pub stats: Stats,
    pub table_nodes: usize,
    pub table_bytes: usize,
    /// The table's identity, its CRC-32 as 8 hex digits (as `gwn explain`
    /// and the firmware print it).
    pub plan_id: Option<String>,
    pub plan_ms: f64,
    /// Why nature wins, when it does.
    pub reason: Option<String>,
    /// How the strategy was found: `search` (the AND/OR search), or the
    /// name of a domain's own planner (`intervals`, `bounded`).
    pub method: &'static str,
    /// Whether no strategy has fewer worst-case steps (in the domain's
    /// model); false for the domains' heuristic planners and searches.
    pub proven_shortest: bool,
    /// The fewest worst-case steps any strategy can have, as far as shown
    /// (`worst_case_steps` when proven shortest; null when unknown).
    pub lower_bound: Option<u32>,
    /// Whether the table passed the domain's independent check (`gwn
    /// verify`) before it was written; `gwn plan` writes no other.
    pub checked: bool,
    /// Plans that failed that check, by the method that made them; a
    /// written plan then came from another method.
    pub rejected: Vec<Rejected>,
    /// What the plan is judged by (`--objective`): `worst`, `expected`,
    /// `within:K` or `chance:P`.
    pub objective: String,
    /// The plan's expected steps under the task's probabilities (given or
    /// defaulted); null where the domain has none.
    pub expected_steps: Option<f64>,
    /// The probability that a run ends in the goal its end claims.
    pub success_probability: Option<f64>,
    /// The entropy of the prior over the initial states, in bits.
    pub entropy_bits: Option<f64>,
    /// For `expected`, `within` and `chance`: the most steps the search
    /// allowed (`--max-depth`, or its default); the figures are the
    /// optimum over every strategy within it.
    pub depth_bound: Option<u32>,
    /// Where the task gave no probabilities, the default taken.
    pub probability_defaults: Vec<String>,
    /// The parts the plan tells apart (empty for a task of one part).
    pub parts: Vec<String>,
    /// What the domain wants said about the plan (`gwn plan` prints each
    /// line): where it placed a beam, which variants it planned for.
    pub notes: Vec<String>,
}

/// A plan that failed the independent check.
#[derive(Clone, Debug, Serialize)]
pub struct Rejected {
    pub method: &'static str,
    pub problems: Vec<String>,
}

/// A strategy found by the search or by a domain's own planner.
pub struct Found<D: Game> {
    pub strategy: Option<Strategy<D>>,
    pub stats: Stats,
    /// Why nature wins, when no strategy was found.
    pub reason: Option<String>,
    pub method: &'static str,
    pub proven_shortest: bool,
    /// Proven fewest steps (without a release), if known.
    pub lower_bound: Option<u32>,
}

#[derive(Clone, Debug)]
pub struct Compiled {
    pub summary: Summary,
    /// The encoded table, when a winning strategy exists.
    pub table: Option<Vec<u8>>,
}

#[derive(Debug, thiserror::Error)]
pub enum CompileError {
    #[error(transparent)]
    Search(#[from] SearchError),
    #[error(transparent)]
    Encode(#[from] EncodeError),
}

/// Searches `domain` and encodes the result.
pub fn run<D: Domain>(
    domain: &D,
    kind: DomainKind,
    kind_name: &'static str,
    name: &str,
    goals: usize,
    options: &Options,
    progress: impl FnMut(&Stats),
) -> Result<Compiled, CompileError> {
    let start = Instant::now();
    let solution = search::solve_with_progress(domain, options, progress)?;
    let found = searched(domain, &solution);
    finish(domain, kind, kind_name, name, goals, found, start)
}

/// What the worst-case search found.
fn searched<D: Domain>(domain: &D, solution: &search::Solution<D>) -> Found<D> {
    Found {
        strategy: solution.strategy(),
        stats: solution.stats.clone(),
        reason: (!solution.solvable()).then(|| explain_failure(domain, solution).join("; ")),
        method: "search",
        proven_shortest: domain.exact(),
        lower_bound: domain.exact().then(|| solution.worst_case()).flatten(),
    }
}

/// Encodes what was found (by the search or a domain's planner started at
/// `start`) and summarises it.
pub fn finish<D: Domain>(
    domain: &D,
    kind: DomainKind,
    kind_name: &'static str,
    name: &str,
    goals: usize,
    found: Found<D>,
    start: Instant,
) -> Result<Compiled, CompileError> {
    finish_promised(domain, (kind, kind_name), name, goals, found, start, None)
}

/// As [`finish`], writing `promise` in the table (version 2).
fn finish_promised<D: Domain>(
    domain: &D,
    (kind, kind_name): (DomainKind, &'static str),
    name: &str,
    goals: usize,
    found: Found<D>,
    start: Instant,
    promise: Option<Promise>,
) -> Result<Compiled, CompileError> {
    let table = found
        .strategy
        .as_ref()
        .map(|s| encode::encode_promised(domain, kind, goals, s, promise.as_ref()))
        .transpose()?;
    // The runtime's own loader must accept what was written.
    let loaded = table
        .as_deref()
        .map(gwn_runtime::Plan::parse)
        .transpose()
        .map_err(|e| EncodeError::Format(format!("the encoded table does not load: {e}")))?;
    let plan_ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(Compiled {
        summary: Summary {
            task: name.to_string(),
            domain: kind_name,
            solvable: found.strategy.is_some(),
            worst_case_steps: found
                .strategy
                .as_ref()
                .map(|s| s.worst_case() + u32::from(domain.release().is_some())),
            stats: found.stats,
            // From the table itself: a release adds nodes the strategy lacks.
            table_nodes: loaded.map_or(0, |p| usize::from(p.node_count())),
            table_bytes: table.as_ref().map_or(0, Vec::len),
            plan_id: loaded.map(|p| format!("{:08x}", p.id())),
            plan_ms,
            reason: found.reason,
            method: found.method,
            proven_shortest: found.strategy.is_some() && found.proven_shortest,
            lower_bound: found
                .lower_bound
                .map(|l| l + u32::from(domain.release().is_some())),
            checked: false,
            rejected: Vec::new(),
            objective: Objective::Worst.to_string(),
            expected_steps: None,
            success_probability: None,
            entropy_bits: None,
            depth_bound: None,
            probability_defaults: Vec::new(),
            parts: domain.identities().map_or_else(Vec::new, |i| i.parts),
            notes: Vec::new(),
        },
        table,
    })
}

/// Steps a `chance` search looks within at most when neither
/// `--max-depth` nor a certain plan bounds it.
pub const CHANCE_DEPTH: u32 = 16;
/// Steps beyond the worst-case optimum an `expected` search looks within
/// when `--max-depth` is not given.
pub const EXPECTED_SLACK: u32 = 2;

/// As [`run`], for a domain with probabilities: plans for
/// `options.objective`, and states every plan's figures.
pub fn run_chance<D: Domain + Chance>(
    domain: &D,
    kind: DomainKind,
    kind_name: &'static str,
    name: &str,
    goals: usize,
    options: &Options,
    mut progress: impl FnMut(&Stats),
) -> Result<Compiled, CompileError> {
    let start = Instant::now();
    let worst = Options {
        objective: Objective::Worst,
        ..*options
    };
    let solution = search::solve_with_progress(domain, &worst, &mut progress)?;
    let release = domain.release().is_some();
    let mut found = searched(domain, &solution);
    let mut depth_bound = None;
    let objective = options.objective;
    if objective != Objective::Worst {
        let bound = match (objective, options.bound, solution.worst_case()) {
            (Objective::Within(k), b, _) => b.map_or(k, |b| b.min(k)),
            (_, Some(b), _) => b,
            (Objective::Expected, None, Some(v)) => v + EXPECTED_SLACK,
            (Objective::Expected, None, None) => 0,
            (_, None, Some(v)) => v.min(CHANCE_DEPTH),
            (_, None, None) => CHANCE_DEPTH,
        };
        let mut search = stochastic::Search::new(domain, options);
        let plan = search.solve(objective, bound)?;
        found.stats.belief_nodes = found.stats.belief_nodes.max(search.nodes());
        found.method = "expectimax";
        found.proven_shortest = domain.exact() && matches!(objective, Objective::Chance(_));
        found.lower_bound = None;
        depth_bound = Some(bound);
        found.reason = match (&plan, objective) {
            (Some(_), _) => None,
            (None, Objective::Chance(p)) => Some(format!(
                "no plan of at most {bound} steps ends in its goal with probability {p} or more (--max-depth to look further)"
            )),
            (None, _) => Some(found.reason.unwrap_or_else(|| {
                format!("no plan of at most {bound} steps reaches a goal on every run (--max-depth to look further)")
            })),
        };
        found.strategy = plan.map(|f| f.strategy);
    }
    let figures = found
        .strategy
        .as_ref()
        .map(|s| stochastic::evaluate(domain, s, release))
        .transpose()
        .map_err(|e| EncodeError::Format(format!("internal: the plan's figures: {e}")))?;
    // `worst` tables stay version 1, byte for byte.
    let promise = match (objective, figures) {
        (Objective::Worst, _) | (_, None) => None,
        (o, Some(v)) => Some(Promise {
            objective: match o {
                Objective::Worst => TableObjective::Worst,
                Objective::Expected => TableObjective::Expected,
                Objective::Within(steps) => TableObjective::Within { steps },
                Objective::Chance(at_least) => TableObjective::Chance { at_least },
            },
            success: v.success.clamp(0.0, 1.0),
            expected_steps: v.steps,
        }),
    };
    let mut c = finish_promised(
        domain,
        (kind, kind_name),
        name,
        goals,
        found,
        start,
        promise,
    )?;
    let s = &mut c.summary;
    s.objective = objective.to_string();
    s.expected_steps = figures.map(|v| v.steps);
    s.success_probability = figures.map(|v| v.success);
    s.entropy_bits = Some(domain.prior().entropy_bits());
    s.depth_bound = depth_bound;
    s.probability_defaults = domain.defaults();
    Ok(c)
}

impl Compiled {
    /// Puts `table` in place of the encoded one (a domain rewrote it, see
    /// [`encode::regoal`]), loading it back and updating the summary.
    pub fn replace_table(&mut self, table: Vec<u8>) -> Result<(), CompileError> {
        let plan = gwn_runtime::Plan::parse(&table)
            .map_err(|e| EncodeError::Format(format!("the rewritten table does not load: {e}")))?;
        self.summary.table_nodes = usize::from(plan.node_count());
        self.summary.table_bytes = table.len();
        self.summary.plan_id = Some(format!("{:08x}", plan.id()));
        self.table = Some(table);
        Ok(())
    }
}
