//! `cargo bench -p flpec-ode`: every method on the reference problems of the conformance
//! suite and on an engine-shaped stiff hybrid problem. Prints a summary table (steps, RHS
//! evaluations, Jacobians, time per run and per step), then runs short criterion measurements.

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use criterion::{criterion_group, criterion_main, Criterion};
use flpec_ode::{Direction, Method, Options, Solver, Stats};
use std::hint::black_box;
use std::time::{Duration, Instant};

type Run = fn(Method) -> Stats;

fn decay(m: Method) -> Stats {
    let o = Options {
        method: m,
        rtol: 1e-8,
        atol: 1e-10,
        ..Options::default()
    };
    integrate(&ExponentialDecay::standard(), o, 0.0, &[1.0; 3], 5.0)
        .expect("decay")
        .stats()
}

fn oscillator(m: Method) -> Stats {
    let o = Options {
        method: m,
        rtol: 1e-8,
        atol: 1e-10,
        ..Options::default()
    };
    integrate(
        &HarmonicOscillator {
            omega_rad_per_s: 1.0,
        },
        o,
        0.0,
        &[1.0, 0.0],
        20.0,
    )
    .expect("oscillator")
    .stats()
}

fn ball(m: Method) -> Stats {
    let ball = Ball {
        direction: Direction::Falling,
    };
    let mut s = Solver::new(&ball, Options::with_method(m), 0.0, &[1.0, 0.0]).expect("ball");
    bounce(&mut s, &ball, 0.9, 10).expect("bounce");
    s.stats()
}

fn robertson(m: Method) -> Stats {
    let o = Options {
        method: m,
        rtol: 1e-6,
        atol: 1e-10,
        ..Options::default()
    };
    integrate(&Robertson, o, 0.0, &[1.0, 0.0, 0.0], 40.0)
        .expect("robertson")
        .stats()
}

fn chain_free(m: Method) -> Stats {
    run_chain(&DeadVolumeChain::standard(), m, 0.1, None)
        .expect("chain")
        .0
        .stats()
}

fn chain_10khz(m: Method) -> Stats {
    run_chain(&DeadVolumeChain::standard(), m, 0.1, Some(1e-4))
        .expect("chain")
        .0
        .stats()
}

fn chain_10khz_analytic(m: Method) -> Stats {
    let sys = DeadVolumeChain {
        analytic_jacobian: true,
        ..DeadVolumeChain::standard()
    };
    run_chain(&sys, m, 0.1, Some(1e-4))
        .expect("chain")
        .0
        .stats()
}

const CASES: [(&str, Run); 7] = [
    ("decay (rtol 1e-8)", decay),
    ("oscillator (rtol 1e-8)", oscillator),
    ("bouncing ball, 10 impacts", ball),
    ("robertson to t=40 (rtol 1e-6)", robertson),
    ("chain25, 0.1 s, free", chain_free),
    ("chain25, 0.1 s, 10 kHz stops", chain_10khz),
    ("chain25, 10 kHz, analytic J", chain_10khz_analytic),
];

/// Mean wall time of one run, over at least 100 ms (and at least 3 runs).
fn time_per_run(run: Run, m: Method) -> Duration {
    let start = Instant::now();
    let mut count = 0u32;
    while count < 3 || start.elapsed() < Duration::from_millis(100) {
        black_box(run(m));
        count += 1;
    }
    start.elapsed() / count
}

fn summary() {
    println!();
    println!(
        "{:<32} {:<7} {:>7} {:>6} {:>8} {:>6} {:>6} {:>7} {:>11} {:>9}",
        "problem", "method", "steps", "rej", "rhs", "jac", "lu", "events", "time/run", "time/step"
    );
    for (name, run) in CASES {
        for m in Method::ALL {
            let s = run(m);
            let t = time_per_run(run, m);
            let per_step = t.as_secs_f64() / s.steps.max(1) as f64;
            println!(
                "{:<32} {:<7} {:>7} {:>6} {:>8} {:>6} {:>6} {:>7} {:>9.3} ms {:>6.2} us",
                name,
                m.name(),
                s.steps,
                s.rejected_steps,
                s.rhs_evaluations,
                s.jacobian_evaluations,
                s.lu_factorisations,
                s.events,
                t.as_secs_f64() * 1e3,
                per_step * 1e6
            );
        }
    }
    println!();
}

fn benches(c: &mut Criterion) {
    summary();
    for (name, run) in CASES {
        let mut group = c.benchmark_group(name);
        group
            .sample_size(10)
            .warm_up_time(Duration::from_millis(200))
            .measurement_time(Duration::from_millis(600));
        for m in Method::ALL {
            group.bench_function(m.name(), |b| b.iter(|| black_box(run(m))));
        }
        group.finish();
    }
}

criterion_group!(solvers, benches);
criterion_main!(solvers);
