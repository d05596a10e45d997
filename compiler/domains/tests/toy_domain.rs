//! A fourth domain, compiled only here: the proof that README's "Adding a
//! domain" steps are enough. A corridor of `cells` cells with the robot in
//! any of them; `left` and `right` move one cell (stopping at the walls), a
//! bump sensor reads 1 at the left wall, and the goal is the left end.
//!
//! Its records are the finite domain's generic ones (`Action::Finite`,
//! `Sensor::Finite`), so its tables are of kind `DomainKind::Finite`: that
//! enum is the table format's, and cannot gain a test-only variant.

use gwn_domains::registry::Registry;
use gwn_domains::report::{depth_problem, Reach, Verdict};
use gwn_domains::simulate::{Nature, SimError, World};
use gwn_domains::source::{Source, TaskError, DEFAULT_INPUT_LIMIT};
use gwn_domains::task::{PlotError, Registration, Task};
use gwn_domains::{finite, squeeze, tray};
use gwn_planner::compile::{CompileError, Compiled};
use gwn_planner::game::{Describe, Encode, Expansion, Game};
use gwn_planner::search::{Options, Stats};
use gwn_runtime::table::Reading;
use gwn_runtime::{Action, DomainKind, Node, Outcome, Plan, Sensor};
use std::path::Path;

/// Step 1: the task, as its file gives it.
#[derive(Clone, Debug)]
struct Corridor {
    name: String,
    cells: u32,
}

/// The file's keys (`domain` is the registry's).
#[derive(serde::Deserialize)]
struct File {
    name: String,
    cells: u32,
}

const LEFT: u16 = 0;
const RIGHT: u16 = 1;
const BUMP: u16 = 0;

impl Corridor {
    fn step(&self, x: u32, action: u16) -> u32 {
        match action {
            LEFT => x.saturating_sub(1),
            _ => (x + 1).min(self.cells - 1),
        }
    }

    fn bump(x: u32) -> u8 {
        u8::from(x == 0)
    }
}

fn cells(b: u64) -> impl Iterator<Item = u32> {
    (0..64).filter(move |x| b >> x & 1 == 1)
}

fn parse(src: &Source) -> Result<Corridor, TaskError> {
    let f: File = src.parse()?;
    if !(2..=64).contains(&f.cells) {
        return Err(src.error(0..0, format!("cells = {}: use 2 to 64", f.cells)));
    }
    Ok(Corridor {
        name: f.name,
        cells: f.cells,
    })
}

/// Step 3: the registration (in the crate, a line in `registry::DOMAINS`).
const TOY: Registration = Registration {
    name: "toy",
    kind: DomainKind::Finite,
    parse: |src| Ok(Box::new(parse(src)?)),
};

const WITH_TOY: &[Registration] = &[
    finite::REGISTRATION,
    squeeze::REGISTRATION,
    tray::REGISTRATION,
    TOY,
];

/// Step 2a: the game. A belief is the set of cells the robot may be in.
impl Game for Corridor {
    type Belief = u64;
    type Action = u16;
    type Sensor = u16;

    fn initial(&self) -> u64 {
        u64::MAX >> (64 - self.cells)
    }

    fn goal(&self, b: &u64) -> Option<usize> {
        (*b == 1).then_some(0)
    }

    fn is_subset(&self, a: &u64, b: &u64) -> bool {
        a & !b == 0
    }

    fn expand(&self, b: &u64, out: &mut Expansion<Self>) {
        for a in [LEFT, RIGHT] {
            let next = cells(*b).fold(0, |m, x| m | 1 << self.step(x, a));
            out.actions.push((a, next));
        }
        let first = out.branches.len();
        for r in 0..2 {
            let part = cells(*b)
                .filter(|x| Corridor::bump(*x) == r)
                .fold(0, |m, x| m | 1 << x);
            if part != 0 {
                out.branches.push((r, part));
            }
        }
        out.sensings.push((BUMP, first..out.branches.len()));
    }
}

/// Step 2b: the table records, the finite domain's.
impl Encode for Corridor {
    type Frame = ();

    fn frame_after(&self, _: &(), _: &u16) {}

    fn action_record(&self, a: &u16, _: &()) -> Action {
        Action::Finite { index: *a }
    }

    fn sensor_record(&self, s: &u16, _: &mut Vec<u8>) -> Sensor {
        Sensor::Finite {
            index: *s,
            readings: 2,
        }
    }
}

impl Describe for Corridor {
    fn describe(&self, b: &u64) -> String {
        format!("{:?}", self.member_names(b))
    }

    fn member_names(&self, b: &u64) -> Vec<String> {
        cells(*b).map(|x| format!("cell {x}")).collect()
    }

    fn action_label(&self, a: &u16) -> String {
        if *a == LEFT { "left" } else { "right" }.into()
    }

    fn sensor_label(&self, _: &u16) -> String {
        "bump".into()
    }

    fn reading_label(&self, _: &u16, branch: u8) -> String {
        branch.to_string()
    }
}

/// Step 2c: what the commands reach.
impl Task for Corridor {
    fn name(&self) -> &str {
        &self.name
    }

    fn registration(&self) -> &'static Registration {
        &TOY
    }

    fn compile(
        &self,
        options: &Options,
        progress: &mut dyn FnMut(&Stats),
    ) -> Result<Compiled, CompileError> {
        gwn_domains::task::plan(&TOY, self, &self.name, 1, options, progress)
    }

    fn verify(&self, plan: &Plan<'_>) -> (Verdict, Reach) {
        check(self, plan)
    }

    fn world<'a>(
        &'a self,
        _plan: &'a Plan<'a>,
        _nature: &'a Nature,
        _trials: usize,
        _seed: u64,
    ) -> Result<Box<dyn World + 'a>, SimError> {
        Ok(Box::new(Walk {
            task: self,
            next: 0,
            at: 0,
        }))
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

/// The independent check: the table run from every cell (actions and the
/// sensor are deterministic, so one path each).
fn check(t: &Corridor, plan: &Plan<'_>) -> (Verdict, Reach) {
    let n = usize::from(plan.node_count());
    let mut problems = Vec::new();
    let mut states = vec![Vec::new(); n];
    let mut steps_to_go = vec![0; n];
    let (mut worst, mut pairs) = (0, 0);
    for start in 0..t.cells {
        let (mut x, mut node, mut path) = (start, plan.root(), Vec::new());
        let end = loop {
            let i = usize::from(node);
            if path.len() > n || i >= n {
                break Err(format!("from cell {start}: no Done within the table"));
            }
            path.push(i);
            states[i].push(x as usize);
            pairs += 1;
            let next = match plan.node(node) {
                Some(Node::Done { goal: 0 }) if x == 0 => break Ok(()),
                Some(Node::Done { .. }) => {
                    break Err(format!("from cell {start}: ends in cell {x}"))
                }
                // The corridor's goal is certain: its plans never hope.
                Some(Node::Hopeful { .. } | Node::GiveUp) => {
                    break Err(format!("from cell {start}: a stochastic leaf"))
                }
                Some(Node::Act { action, next }) => match plan.action(action) {
                    Some(Action::Finite { index }) if index <= RIGHT => {
                        x = t.step(x, index);
                        Some(next)
                    }
                    _ => None,
                },
                Some(Node::Sense { sensor, first_edge }) => match plan.sensor(sensor) {
                    Some(Sensor::Finite { index: BUMP, .. }) => {
                        plan.child(first_edge, Corridor::bump(x))
                    }
                    _ => None,
                },
                None => None,
            };
            match next {
                Some(c) => node = c,
                None => break Err(format!("node {i}: not a corridor record")),
            }
        };
        problems.extend(end.err());
        let steps = path.len() as u32 - 1;
        worst = worst.max(steps);
        for (k, i) in path.into_iter().enumerate() {
            steps_to_go[i] = steps_to_go[i].max(steps - k as u32);
        }
    }
    problems.extend(depth_problem(worst, plan.max_depth()));
    for s in &mut states {
        s.sort_unstable();
        s.dedup();
    }
    let verdict = Verdict {
        ok: problems.is_empty(),
        worst_case_steps: worst,
        stated_depth: plan.max_depth(),
        table_nodes: n,
        pairs_checked: pairs,
        problems,
        success_probability: None,
        expected_steps: None,
        hopeful: 0,
        hopeful_right: 0,
        gave_up: 0,
    };
    let labels = states.iter().map(|s| format!("{s:?}")).collect();
    let reach = Reach {
        states,
        labels,
        steps_to_go,
    };
    (verdict, reach)
}

/// Nature for `gwn simulate`: every start cell once, whatever the nature
/// asked for (the corridor has no choice of outcome to make).
struct Walk<'a> {
    task: &'a Corridor,
    next: u32,
    at: u32,
}

impl World for Walk<'_> {
    fn begin(&mut self) -> Result<Option<String>, SimError> {
        if self.next == self.task.cells {
            return Ok(None);
        }
        self.at = self.next;
        self.next += 1;
        Ok(Some(format!("in cell {}", self.at)))
    }

    fn act(&mut self, _: u16, action: Action) -> Result<(), SimError> {
        match action {
            Action::Finite { index } if index <= RIGHT => {
                self.at = self.task.step(self.at, index);
                Ok(())
            }
            a => Err(SimError::Mismatch(format!("{a:?} is not a corridor move"))),
        }
    }

    fn sense(&mut self, _: u16, _: Sensor) -> Result<Reading, SimError> {
        Ok(Reading::from(Corridor::bump(self.at)))
    }

    fn judge(&self, _: u16, o: &Outcome) -> Option<String> {
        (o.goal != 0 || self.at != 0).then(|| format!("ended in cell {}", self.at))
    }

    fn exhausted(&self) -> bool {
        self.next == self.task.cells
    }
}

const TASK: &str = "domain = \"toy\"\nname = \"corridor\"\ncells = 6\n";

fn registry() -> Registry<'static> {
    Registry {
        domains: WITH_TOY,
        input_limit: DEFAULT_INPUT_LIMIT,
        deadline: None,
    }
}

#[test]
fn the_toy_registers_plans_verifies_encodes_and_loads() {
    let t = registry()
        .parse(Path::new("corridor.toml"), TASK)
        .expect("the toy parses");
    assert_eq!(t.domain(), "toy");
    let c = t.compile(&Options::default(), &mut |_| {}).unwrap();
    assert!(c.summary.solvable);
    // Five steps left from the far end; the bump sensor cannot save one.
    assert_eq!(c.summary.worst_case_steps, Some(5));
    let bytes = c.table.expect("a table");
    let plan = Plan::parse(&bytes).expect("the table loads");
    assert_eq!(plan.domain(), DomainKind::Finite);
    let (v, reach) = t.verify(&plan);
    assert!(v.ok, "{:?}", v.problems);
    assert_eq!((v.worst_case_steps, v.stated_depth), (5, 5));
    assert_eq!(
        reach.states[usize::from(plan.root())],
        vec![0, 1, 2, 3, 4, 5]
    );
    let r = t.simulate(&plan, &Nature::Every, 100, 0).unwrap();
    assert_eq!((r.trials, r.successes, r.max_steps), (6, 6, 5));
}

/// The check is independent of the planner: a table for a shorter corridor
/// fails against this one.
#[test]
fn a_table_for_another_corridor_fails_the_check() {
    let short = registry()
        .parse(Path::new("short.toml"), &TASK.replace("6", "3"))
        .unwrap();
    let bytes = short
        .compile(&Options::default(), &mut |_| {})
        .unwrap()
        .table
        .unwrap();
    let plan = Plan::parse(&bytes).unwrap();
    let t = registry().parse(Path::new("corridor.toml"), TASK).unwrap();
    let (v, _) = t.verify(&plan);
    assert!(!v.ok);
    assert!(
        v.problems
            .iter()
            .any(|p| p.contains("from cell 5: ends in cell 3")),
        "{:?}",
        v.problems
    );
}

#[test]
fn the_registry_names_only_its_domains() {
    let e = gwn_domains::registry::parse(Path::new("corridor.toml"), TASK).unwrap_err();
    assert_eq!(
        e.message,
        "unknown domain \"toy\"; expected one of: finite, squeeze, tray"
    );
    let e = registry()
        .parse(Path::new("x.toml"), "domain = \"maze\"\n")
        .unwrap_err();
    assert_eq!(
        e.message,
        "unknown domain \"maze\"; expected one of: finite, squeeze, tray, toy"
    );
    let e = registry()
        .parse(Path::new("x.toml"), &TASK.replace("6", "1"))
        .unwrap_err();
    assert_eq!(e.message, "cells = 1: use 2 to 64");
}

/// What a domain leaves out is refused in its name.
#[test]
fn the_defaults_name_the_domain() {
    let t = registry().parse(Path::new("corridor.toml"), TASK).unwrap();
    match t.plot(Path::new("unused")) {
        Err(e @ PlotError::NoPictures(_)) => {
            assert_eq!(e.to_string(), "the toy domain has no pictures")
        }
        other => panic!("{other:?}"),
    }
}
