//! A tray bottom with friction (`[tray] bottom_friction`): the planner
//! chooses the tilt's size, `verify` checks the plan at the size its rig
//! record gives, a size the bottom holds the part at is refused where the
//! file gives it, and the engine runs the plan as promised.

mod common;

use gwn_domains::report::Settings;
use gwn_domains::tray::TrayTask;
use gwn_planner::search::Options;
use gwn_runtime::tray::TrayConfig;
use gwn_runtime::Plan;

const TASK: &str = "figures/tray-triangle-bottom-0.1.toml";

fn tilt_of(bytes: &[u8]) -> f32 {
    let plan = Plan::parse(bytes).unwrap();
    TrayConfig::decode(plan.rig_config()).unwrap().tilt_deg
}

#[test]
fn the_planner_chooses_a_tilt_the_bottom_lets_move() {
    let t = common::load(TASK);
    let c = common::compile(&*t, &Options::default());
    let bytes = c.table.unwrap();
    // tan 10° = 0.18 beats μb = 0.1, but at 10° to 25° no plan exists.
    assert_eq!(tilt_of(&bytes), 30.0);
    assert!(
        c.summary
            .notes
            .iter()
            .any(|n| n.contains("tilt size chosen")),
        "{:?}",
        c.summary.notes
    );
    let plan = Plan::parse(&bytes).unwrap();
    let (v, _) = t.verify(&plan);
    assert!(v.ok, "{:?}", v.problems);
    // The same table with another tilt in its rig record is checked at
    // that size, where the bottom resists more: it fails.
    let task: TrayTask = common::load_as(TASK);
    let other = task.at_tilt(15.0);
    let mut rewritten = bytes.clone();
    let at = rewritten
        .windows(plan.rig_config().len())
        .position(|w| w == plan.rig_config())
        .unwrap();
    rewritten[at..at + plan.rig_config().len()].copy_from_slice(&other.rig.encode());
    let crc = gwn_runtime::table::crc32(&rewritten[..rewritten.len() - 4]);
    let n = rewritten.len();
    rewritten[n - 4..].copy_from_slice(&crc.to_le_bytes());
    let plan = Plan::parse(&rewritten).unwrap();
    assert_eq!(tilt_of(&rewritten), 15.0);
    let (v, _) = t.verify(&plan);
    assert!(!v.ok, "a 30° plan passed at 15°");
}

#[test]
fn a_tilt_the_bottom_holds_the_part_at_is_refused() {
    let dir = std::env::temp_dir().join(format!("gwn-bottom-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(common::plans_dir().join(TASK)).unwrap();
    let file = dir.join("held.toml");
    let held = text.replace(
        "bottom_friction = 0.1",
        "tilt_deg = 10\nbottom_friction = 0.2",
    );
    std::fs::write(&file, &held).unwrap();
    let e = gwn_domains::registry::load(&file)
        .err()
        .unwrap()
        .to_string();
    let line = held
        .lines()
        .position(|l| l.starts_with("bottom_friction"))
        .unwrap()
        + 1;
    assert!(e.contains(&format!(":{line}:")), "{e}");
    assert!(e.contains("friction angle 11.3°"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_engine_runs_bottom_plans_as_promised() {
    let t = common::load(TASK);
    let settings = Settings {
        cases: 30,
        random_parts: false,
        plan_trials: 10,
        seed: 7,
        ..Settings::default()
    };
    let v = t.validate(&settings, &mut |_, _, _| {}).unwrap().0;
    assert!(v.agreement >= 0.95, "{:?}", v.disagreements);
    assert_eq!(v.plan_success, Some(1.0), "{:?}", v.plan_failures);
}
