//! `verify` as strong as what the README claims for it: every shipped plan
//! passes, and tables altered where the planner's assumptions live (the
//! stated depth, the rig section, a tilt near a critical azimuth) fail.

mod common;

use gwn_domains::tray::{TrayModel, TrayTask, TILT_SLACK};
use gwn_runtime::table::{crc32, Wire};
use gwn_runtime::{Action, Plan};

/// `bytes` re-sealed after `edit` changes its wire form.
fn altered<'a>(bytes: &'a [u8], edit: impl Fn(&mut Wire<'a>)) -> Vec<u8> {
    let out = resealed(bytes, edit);
    Plan::parse(&out).expect("an altered table still loads");
    out
}

/// As `altered`, whether or not the loader takes the result.
fn resealed<'a>(bytes: &'a [u8], edit: impl Fn(&mut Wire<'a>)) -> Vec<u8> {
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
    seal(&wire)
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
        // X.gwn, X.blind.gwn and stochastic plans X.OBJ.gwn are X.toml's.
        let task = format!("{}.toml", stem.split('.').next().unwrap_or(&stem));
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
            let t = resealed(&table, |w| w.sections.rig = bad);
            // A rig section of no domain's, or of another's, the loader
            // refuses before verify sees it.
            match Plan::parse(&t) {
                Err(e) => assert_eq!(e.code(), gwn_runtime::Code::ForeignRecord, "{task}: {e}"),
                Ok(_) => {
                    let p = problems(task, &t);
                    assert!(!p.is_empty(), "{task} with rig {bad:02x?} verified");
                }
            }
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
                let t = altered(&table, |w| w.sections.actions = &actions);
                caught += usize::from(!problems(name, &t).is_empty());
            }
        }
    }
    assert!(caught > 0, "no tilt near a class edge failed");
}

/// Every field of a squeeze table's sensing sections against the task:
/// a threshold's millimetres (what `explain` prints), its counts (what the
/// controller compares), a sensor's bins, stray data, a release the task
/// does not ask for. Each alteration alone fails `verify`.
#[test]
fn a_squeeze_table_s_sensing_fields_are_checked() {
    use gwn_runtime::table::{encode_threshold, ACTION_BYTES, SENSOR_BYTES, THRESHOLD_BYTES};
    let task = "squeeze-sensing.toml";
    let table = common::table(task);
    let plan = Plan::parse(&table).unwrap();
    assert!(problems(task, &table).is_empty());
    let data = plan.data().to_vec();
    let (counts, mm) = plan.threshold(1).unwrap();
    let at = THRESHOLD_BYTES;
    let with = |c: i32, m: f32| {
        let mut d = data.clone();
        d[at..2 * at].copy_from_slice(&encode_threshold(c, m));
        d
    };
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (with(counts, 1.0), "says 1.000 mm"),
        (with(counts, mm + 0.01), "mm, where the task's bin edge"),
        (with(counts + 1, mm), "counts, where the task's bin edge"),
        (with(counts - 1, mm), "counts, where the task's bin edge"),
        (
            [&data[..], &encode_threshold(i32::MAX, 1e6)].concat(),
            "the data section holds",
        ),
    ];
    for (d, needle) in &cases {
        let t = altered(&table, |w| w.sections.data = d);
        let p = problems(task, &t);
        assert!(p.iter().any(|p| p.contains(needle)), "{needle}: {p:?}");
    }
    // Fewer bins on the same thresholds.
    let mut sensors = plan.sensor_count();
    let mut bins_changed = false;
    for s in 0..plan.sensor_count() {
        if let Some(gwn_runtime::Sensor::Separation { bins, first }) = plan.sensor(s) {
            let fewer = gwn_runtime::Sensor::Separation {
                bins: bins - 1,
                first,
            };
            let mut raw = Vec::new();
            for k in 0..plan.sensor_count() {
                let r = if k == s {
                    fewer
                } else {
                    plan.sensor(k).unwrap()
                };
                raw.extend(r.encode());
            }
            assert_eq!(raw.len(), SENSOR_BYTES * usize::from(plan.sensor_count()));
            let t = altered(&table, |w| w.sections.sensors = &raw);
            let p = problems(task, &t);
            assert!(
                p.iter()
                    .any(|p| p.contains("bins; the task's sensor has 4")),
                "{p:?}"
            );
            bins_changed = true;
            sensors -= 1;
        }
    }
    assert!(bins_changed && sensors == 0);
    // A squeeze record turned into opening the jaws.
    let mut raw = Vec::new();
    for i in 0..plan.action_count() {
        let a = if i == 0 {
            Action::Open
        } else {
            plan.action(i).unwrap()
        };
        raw.extend(a.encode());
    }
    assert_eq!(raw.len(), ACTION_BYTES * usize::from(plan.action_count()));
    let t = altered(&table, |w| w.sections.actions = &raw);
    let p = problems(task, &t);
    assert!(p.iter().any(|p| p.contains("opens the jaws")), "{p:?}");
}
