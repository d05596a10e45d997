//! The AND/OR search on small games written here, whose optimal values are
//! known by hand: the planner's own tests, with no domain crate. (The
//! domains' games are checked against brute force in tests/tests/oracle.rs.)

use gwn_planner::game::{Expansion, Game};
use gwn_planner::search::{solve, Choice, Options, Strategy};

/// Cells 0..n of a corridor; a belief is the set of cells the part may be
/// in, as bits. `Left` and `Right` move every cell one step (walls stop
/// them); `Shake` may leave a cell or move it right (nature chooses);
/// `Low`/`High` read bit 0 or bit 1 of the cell. Goals are the beliefs
/// listed in `goals`.
#[derive(Debug)]
struct Corridor {
    cells: u32,
    initial: u32,
    goals: Vec<u32>,
    actions: Vec<Move>,
    sensors: Vec<u8>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Move {
    Left,
    Right,
    Shake,
}

impl Corridor {
    fn image(&self, b: u32, m: Move) -> u32 {
        let last = self.cells - 1;
        (0..self.cells)
            .filter(|c| b & (1 << c) != 0)
            .map(|c| match m {
                Move::Left => 1 << c.saturating_sub(1),
                Move::Right => 1 << (c + 1).min(last),
                Move::Shake => (1 << c) | (1 << (c + 1).min(last)),
            })
            .fold(0, |a, c| a | c)
    }
}

impl Game for Corridor {
    type Belief = u32;
    type Action = Move;
    type Sensor = u8;

    fn initial(&self) -> u32 {
        self.initial
    }

    fn goal(&self, b: &u32) -> Option<usize> {
        self.goals.iter().position(|g| b & !g == 0)
    }

    fn is_subset(&self, a: &u32, b: &u32) -> bool {
        a & !b == 0
    }

    fn expand(&self, b: &u32, out: &mut Expansion<Self>) {
        for &m in &self.actions {
            out.push_action(m, self.image(*b, m));
        }
        for &bit in &self.sensors {
            let ones: u32 = (0..self.cells)
                .filter(|c| c >> bit & 1 == 1)
                .map(|c| 1 << c)
                .sum();
            let split = [(0u8, b & !ones), (1u8, b & ones)];
            out.push_sensing(bit, split.into_iter().filter(|(_, r)| *r != 0));
        }
    }
}

fn solved(g: &Corridor) -> (Option<u32>, Option<Strategy<Corridor>>) {
    let s = solve(g, &Options::default()).expect("a small game solves");
    (s.worst_case(), s.strategy())
}

/// The longest path of `s` from node `at` to a `Done`.
fn depth(s: &Strategy<Corridor>, at: usize) -> u32 {
    match &s.nodes[at].choice {
        Choice::Done { .. } | Choice::Hope { .. } | Choice::GiveUp => 0,
        Choice::Act { next, .. } => 1 + depth(s, *next),
        Choice::Sense { branches, .. } => {
            1 + branches
                .iter()
                .map(|(_, c)| depth(s, *c))
                .max()
                .unwrap_or(0)
        }
    }
}

#[test]
fn a_sensorless_funnel_takes_the_corridor_length() {
    // From anywhere in 5 cells, four pushes left reach cell 0; no fewer can.
    let g = Corridor {
        cells: 5,
        initial: 0b11111,
        goals: vec![0b00001],
        actions: vec![Move::Left, Move::Right],
        sensors: vec![],
    };
    let (worst, strategy) = solved(&g);
    assert_eq!(worst, Some(4));
    let s = strategy.expect("a strategy");
    assert_eq!(depth(&s, 0), 4);
    assert!(s.nodes.iter().all(|n| !matches!(
        n.choice,
        Choice::Act {
            action: Move::Right,
            ..
        }
    )));
}

#[test]
fn nature_picks_the_worse_reading() {
    // Four cells, any one cell a goal: two sensings tell the cell; one
    // does not, whichever reading nature gives.
    let g = Corridor {
        cells: 4,
        initial: 0b1111,
        goals: vec![0b0001, 0b0010, 0b0100, 0b1000],
        actions: vec![],
        sensors: vec![0, 1],
    };
    let (worst, strategy) = solved(&g);
    assert_eq!(worst, Some(2));
    let s = strategy.expect("a strategy");
    let Choice::Sense { branches, .. } = &s.nodes[0].choice else {
        panic!("the root senses: {:?}", s.nodes[0].choice);
    };
    assert_eq!(branches.len(), 2, "both readings are answered");
    assert_eq!(depth(&s, 0), 2);
}

#[test]
fn sensors_that_cannot_help_cost_nothing() {
    // Cells 0..4, goal cell 3. Pushing right alone takes 3 steps from
    // {0, 1, 2, 3}; no sensing helps a funnel against the wall, so the
    // value stays 3 even with sensors: the search must not pay for them.
    let g = Corridor {
        cells: 4,
        initial: 0b1111,
        goals: vec![0b1000],
        actions: vec![Move::Right],
        sensors: vec![0, 1],
    };
    assert_eq!(solved(&g).0, Some(3));
}

#[test]
fn nature_wins_when_no_move_narrows_the_belief() {
    // Shake only spreads the part; with the goal a single cell and no
    // sensor, nothing reaches it.
    let g = Corridor {
        cells: 3,
        initial: 0b011,
        goals: vec![0b001],
        actions: vec![Move::Shake],
        sensors: vec![],
    };
    let (worst, strategy) = solved(&g);
    assert_eq!(worst, None);
    assert!(strategy.is_none());
}

#[test]
fn nature_may_give_the_bad_outcome_every_time() {
    // Shake moves the part from cell 0 to cell 1 or leaves it; a sensor
    // tells which. Luck would win in a few tries, but nature can answer
    // "still in 0" forever: no strategy wins in the worst case.
    let g = Corridor {
        cells: 3,
        initial: 0b001,
        goals: vec![0b010],
        actions: vec![Move::Shake],
        sensors: vec![0],
    };
    assert_eq!(solved(&g).0, None);
    // A push, which nature cannot spoil, wins in one step.
    let g = Corridor {
        actions: vec![Move::Shake, Move::Right],
        ..g
    };
    assert_eq!(solved(&g).0, Some(1));
}
