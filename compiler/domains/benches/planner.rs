//! Planner throughput on generated finite tasks, and table size.
//!
//! Criterion reports time and belief-node expansions per second for random
//! tasks of 16, 64, 256 and 1024 states (3 nondeterministic actions, 2 noisy
//! sensors). After the timed runs it prints, per task, the search size, the
//! peak heap (from a counting allocator) and the table's bytes per node,
//! including identification tasks whose plans are large trees.

use criterion::{criterion_group, Criterion, Throughput};
use gwn_domains::explicit::FiniteTask;
use gwn_domains::finite::generate::{identify, task, Shape};
use gwn_domains::task::Task;
use gwn_planner::compile::Compiled;
use gwn_planner::search::Options;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Relaxed) + layout.size();
        PEAK.fetch_max(live, Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

fn random(states: usize) -> FiniteTask {
    let shape = Shape {
        states,
        actions: 3,
        sensors: 2,
        nondeterminism: 0.1,
        noise: 0.05,
    };
    task(shape, 1)
}

fn plan(t: &FiniteTask) -> Compiled {
    t.compile(&Options::default(), &mut |_| {}).expect("plan")
}

fn planner(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan_random");
    for states in [16, 64, 256, 1024] {
        let t = random(states);
        let expansions = plan(&t).summary.stats.expansions;
        group.throughput(Throughput::Elements(expansions as u64));
        if states >= 256 {
            group.sample_size(10);
        }
        group.bench_function(format!("{states}_states"), |b| b.iter(|| plan(&t)));
    }
    group.finish();
}

/// Per task: the search, the peak heap (counting allocator), the median
/// search time (`plan_ms`) of `runs` plans and the table's size; printed, and written as JSON
/// to `GWN_BENCH_JSON` when that is set (cargo xtask figures).
fn figures() {
    println!("\ntask              states  depth  belief_nodes  expansions  peak_heap_MiB  median_ms  Mexp/s  table_nodes  bytes/node");
    let tasks: Vec<FiniteTask> = [16, 64, 256, 1024]
        .into_iter()
        .map(random)
        .chain([6, 8, 10].into_iter().map(identify))
        .collect();
    let mut rows = Vec::new();
    for t in &tasks {
        let before = LIVE.load(Relaxed);
        PEAK.store(before, Relaxed);
        let c = plan(t);
        let peak = (PEAK.load(Relaxed) - before) as f64 / (1 << 20) as f64;
        let runs = if c.summary.stats.expansions > 100_000 {
            3
        } else {
            11
        };
        // The search's own time (`plan_ms`), as `gwn plan --json` gives it.
        let mut ms: Vec<f64> = (0..runs).map(|_| plan(t).summary.plan_ms).collect();
        ms.sort_by(f64::total_cmp);
        let median = ms[runs / 2];
        let s = &c.summary;
        println!(
            "{:<17} {:>6}  {:>5}  {:>12}  {:>10}  {:>13.1}  {:>9.1}  {:>6.2}  {:>11}  {:>10.2}",
            s.task,
            t.states.len(),
            s.worst_case_steps.map_or("-".into(), |d| d.to_string()),
            s.stats.belief_nodes,
            s.stats.expansions,
            peak,
            median,
            s.stats.expansions as f64 / median / 1e3,
            s.table_nodes,
            s.table_bytes as f64 / s.table_nodes.max(1) as f64
        );
        rows.push(serde_json::json!({
            "task": s.task,
            "states": t.states.len(),
            "depth": s.worst_case_steps,
            "belief_nodes": s.stats.belief_nodes,
            "expansions": s.stats.expansions,
            "peak_heap_mib": peak,
            "runs": runs,
            "median_ms": median,
            "worst_ms": ms[runs - 1],
            "expansions_per_s": s.stats.expansions as f64 / median * 1e3,
            "table_nodes": s.table_nodes,
            "table_bytes": s.table_bytes,
        }));
    }
    write_json(&serde_json::Value::Array(rows));
}

fn write_json(v: &serde_json::Value) {
    if let Some(path) = std::env::var_os("GWN_BENCH_JSON") {
        let text = serde_json::to_string_pretty(v).expect("JSON");
        std::fs::write(&path, text).expect("GWN_BENCH_JSON is writable");
    }
}

criterion_group!(benches, planner);

fn main() {
    // cargo xtask figures wants the figures only.
    if std::env::var_os("GWN_BENCH_JSON").is_none() {
        benches();
        Criterion::default().configure_from_args().final_summary();
    }
    figures();
}
