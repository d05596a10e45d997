//! `verify` as strong as what the README claims for it: every shipped plan
//! passes, and tables altered where the planner's assumptions live (the
//! stated depth, the rig section, a tilt near a critical azimuth) fail.

mod common;

use gwn_domains::tray::{TrayModel, TrayTask, TILT_SLACK};
use gwn_runtime::table::{crc32, Wire};
use gwn_runtime::{Action, Plan};

/// `bytes` re-sealed after `edit` changes its wire form.
fn altered<'a>(bytes: &'a [u8], edit: impl Fn(&mut Wire<'a>)) -> Vec<u8> {
    let body = &bytes[..bytes.len() - 4];
    let mut wire: Wire<'a> = postcard::from_bytes(body).unwrap();
    edit(&mut wire);
    let seal = |w: &Wire<'_>| {
        let mut b = postcard::to_allocvec(w).unwrap();
        b.extend(crc32(&b).to_le_bytes());
        b
    };
    for _ in 0..3 {
        wire.header.total_len = seal(&wire).len() as u32;
    }
    let out = seal(&wire);
    Plan::parse(&out).expect("an altered table still loads");
    out
}

fn problems(task: &str, table: &[u8]) -> Vec<String> {
    let v = common::load(task).verify(&Plan::parse(table).unwrap()).0;
    assert_eq!(v.ok, v.problems.is_empty());
    v.problems
}

#[test]
fn every_shipped_plan_verifies_against_its_task() {
    let mut checked = 0;
    for entry in std::fs::read_dir(common::plans_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|x| x != "gwn") {
            continue;
        }
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let task = format!("{}.toml", stem.trim_end_matches(".blind"));
        let bytes = std::fs::read(&path).unwrap();
        let p = problems(&task, &bytes);
        assert!(p.is_empty(), "{}: {p:?}", path.display());
        checked += 1;
    }
    assert!(checked >= 12, "{checked} plans");
}

#[test]
fn a_stated_depth_other_than_the_worst_case_fails() {
    for task in [
        "cam-dial.toml",
        "squeeze-triangle.toml",
        "tray-triangle.toml",
    ] {
        let table = common::table(task);
        let depth = Plan::parse(&table).unwrap().max_depth();
        for stated in [u32::MAX, depth + 1, depth - 1] {
            let t = altered(&table, |w| w.header.max_depth = stated);
            let p = problems(task, &t);
            assert!(
                p.iter().any(|p| p.contains("stated depth")),
                "{task} at {stated}: {p:?}"
            );
        }
    }
}

#[test]
fn a_rig_section_not_the_task_s_fails() {
    for task in [
        "tray-triangle.toml",
        "squeeze-triangle.toml",
        "cam-dial.toml",
    ] {
        let table = common::table(task);
        let rig = Plan::parse(&table).unwrap().rig_config().to_vec();
        let ones = vec![0xFF; rig.len().max(8)];
        let mut changed = rig.clone();
        if let Some(b) = changed.get_mut(5) {
            *b ^= 0x40;
        } else {
            changed.push(1);
        }
        let empty: &[u8] = &[];
        for bad in [empty, &ones, &changed] {
            if bad == rig.as_slice() {
                continue;
            }
            let t = altered(&table, |w| w.rig = bad);
            let p = problems(task, &t);
            assert!(!p.is_empty(), "{task} with rig {bad:02x?} verified");
        }
    }
}

/// Tilts moved within their class, next to one of its edges: the
/// exact-azimuth outcome is unchanged, but within `TILT_SLACK` the
/// neighbour class's is not, and for some tilt that breaks the plan.
#[test]
fn tilts_are_checked_over_the_whole_slack() {
    let mut caught = 0;
    for name in [
        "tray-triangle.toml",
        "tray-trapezoid.toml",
        "tray-allen-wrench.toml",
    ] {
        let task: TrayTask = common::load_as(name);
        let model = TrayModel::new(&task, true);
        let critical = model.tray.critical(&model.poses);
        let table = common::table(name);
        let plan = Plan::parse(&table).unwrap();
        for k in 0..plan.action_count() {
            let Some(Action::Tilt { azimuth }) = plan.action(k) else {
                continue;
            };
            let a = f64::from(azimuth);
            let below = critical
                .iter()
                .copied()
                .filter(|c| *c < a)
                .fold(f64::NAN, f64::max);
            let above = critical
                .iter()
                .copied()
                .filter(|c| *c > a)
                .fold(f64::NAN, f64::min);
            for edge in [below + TILT_SLACK / 2.0, above - TILT_SLACK / 2.0] {
                if !edge.is_finite() || (edge - a).abs() < TILT_SLACK / 2.0 {
                    continue;
                }
                let actions: Vec<u8> = (0..plan.action_count())
                    .flat_map(|i| {
                        let x = plan.action(i).unwrap();
                        match (i == k, x) {
                            (true, Action::Tilt { .. }) => Action::Tilt {
                                azimuth: edge as f32,
                            }
                            .encode(),
                            _ => x.encode(),
                        }
                    })
                    .collect();
                let t = altered(&table, |w| w.actions = &actions);
                caught += usize::from(!problems(name, &t).is_empty());
            }
        }
    }
    assert!(caught > 0, "no tilt near a class edge failed");
}
