//! Planner throughput on generated finite tasks, and table size.
//!
//! Criterion reports time and belief-node expansions per second for random
//! tasks of 16, 64, 256 and 1024 states (3 nondeterministic actions, 2 noisy
//! sensors). After the timed runs it prints, per task, the search size, the
//! peak heap (from a counting allocator) and the table's bytes per node,
//! including identification tasks whose plans are large trees.

use criterion::{criterion_group, Criterion, Throughput};
use gwn_domains::finite::generate::{identify, task, Shape};
use gwn_domains::finite::FiniteTask;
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
        let expansions = plan(&t).summary.expansions;
        group.throughput(Throughput::Elements(expansions as u64));
        if states >= 256 {
            group.sample_size(10);
        }
        group.bench_function(format!("{states}_states"), |b| b.iter(|| plan(&t)));
    }
    group.finish();
}

fn figures() {
    println!("\ntask              states  depth  belief_nodes  expansions  peak_heap_MiB  ms      Mexp/s  table_nodes  bytes/node");
    let tasks: Vec<FiniteTask> = [16, 64, 256, 1024]
        .into_iter()
        .map(random)
        .chain([6, 8, 10].into_iter().map(identify))
        .collect();
    for t in &tasks {
        let before = LIVE.load(Relaxed);
        PEAK.store(before, Relaxed);
        let c = plan(t);
        let peak = PEAK.load(Relaxed) - before;
        let s = &c.summary;
        println!(
            "{:<17} {:>6}  {:>5}  {:>12}  {:>10}  {:>13.1}  {:>6.1}  {:>6.2}  {:>11}  {:>10.2}",
            s.task,
            t.states.len(),
            s.worst_case_steps.map_or("-".into(), |d| d.to_string()),
            s.belief_nodes,
            s.expansions,
            peak as f64 / (1 << 20) as f64,
            s.plan_ms,
            s.expansions as f64 / s.plan_ms / 1e3,
            s.table_nodes,
            s.table_bytes as f64 / s.table_nodes.max(1) as f64
        );
    }
}

criterion_group!(benches, planner);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
    figures();
}
