//! Interrupts and output limits of the integrators: a request stops a run with
//! `Interrupted`, a never-set interrupt leaves the step sequence bit for bit
//! unchanged, a full recorder stops a run with `OutputLimit`, and a huge
//! allocation is an error instead of an abort.

use geardyn_core::integrate::dop853::{self, Dop853Options};
use geardyn_core::integrate::{rk4, Interrupt, NoObserver, Observer, Recorder, INTERRUPT_STRIDE};
use geardyn_core::models::{Gear8, Gear8Params};
use geardyn_core::solve::{propagate, Solver};
use geardyn_core::GearError;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

fn gear() -> (Gear8, Vec<f64>) {
    let m = Gear8::new(Gear8Params { er: 4.8e-5, ..Gear8Params::zhou2015() }).unwrap();
    let x = m.static_equilibrium().unwrap().to_vec();
    (m, x)
}

#[test]
fn a_set_flag_stops_both_integrators_before_the_first_step() {
    let (m, x0) = gear();
    let flag = Arc::new(AtomicBool::new(true));
    let opts = Dop853Options { interrupt: Interrupt::from_flag(flag.clone()), ..Dop853Options::new(&m, 1e-9) };
    let mut x = x0.clone();
    assert_eq!(dop853::integrate(&m, 0.0, &mut x, 1.0, &opts, &mut NoObserver), Err(GearError::Interrupted { t: 0.0 }));
    let mut x = x0.clone();
    let ro = rk4::Rk4Options { save_every: 1, interrupt: opts.interrupt.clone(), ..rk4::Rk4Options::new(1e-5) };
    let r = rk4::integrate(&m, 0.0, &mut x, 1.0, &ro, &mut NoObserver);
    assert_eq!(r, Err(GearError::Interrupted { t: 0.0 }));
    assert_eq!(x, x0); // nothing integrated
}

#[test]
fn the_poll_is_asked_every_stride_and_stops_the_run_where_it_says() {
    let (m, x0) = gear();
    let asked = Arc::new(AtomicU64::new(0));
    let a = asked.clone();
    // stop at the third check: after 2 * INTERRUPT_STRIDE step attempts
    let interrupt = Interrupt::from_poll(move || a.fetch_add(1, Ordering::Relaxed) >= 2);
    let opts = Dop853Options { interrupt, ..Dop853Options::new(&m, 1e-9) };
    let mut x = x0.clone();
    let r = dop853::integrate(&m, 0.0, &mut x, 100.0, &opts, &mut NoObserver);
    assert!(matches!(r, Err(GearError::Interrupted { t }) if t > 0.0 && t < 100.0), "{r:?}");
    assert_eq!(asked.load(Ordering::Relaxed), 3);
    // the same through the analyses' entry point
    let meth = Solver::dop853(&m, 1e-9).with_interrupt(Interrupt::from_flag(Arc::new(AtomicBool::new(true))));
    let mut x = x0.clone();
    assert!(matches!(propagate(&m, 0.0, &mut x, 1.0, &meth, &mut NoObserver), Err(GearError::Interrupted { .. })));
    assert!(INTERRUPT_STRIDE >= 256 && INTERRUPT_STRIDE <= 8192);
}

#[test]
fn an_interrupt_that_is_never_requested_changes_nothing() {
    let (m, x0) = gear();
    let t_end = 0.3; // 80 mesh periods with contact loss: about 3000 steps, so the poll is asked
    let asked = Arc::new(AtomicU64::new(0));
    let a = asked.clone();
    let plain = Dop853Options::new(&m, 1e-9);
    let watched = Dop853Options { interrupt: Interrupt::from_poll(move || a.fetch_add(1, Ordering::Relaxed) > u64::MAX - 1), ..plain.clone() };
    let (mut xa, mut xb) = (x0.clone(), x0.clone());
    let (mut ra, mut rb) = (Recorder::new(16), Recorder::new(16));
    let sa = dop853::integrate(&m, 0.0, &mut xa, t_end, &plain, &mut ra).unwrap();
    let sb = dop853::integrate(&m, 0.0, &mut xb, t_end, &watched, &mut rb).unwrap();
    assert!(asked.load(Ordering::Relaxed) >= 2);
    assert_eq!(sa, sb);
    assert_eq!(ra.t, rb.t);
    assert_eq!(ra.x, rb.x); // bit for bit
    assert_eq!(xa, xb);
    // RK4 as well
    let (mut xa, mut xb) = (x0.clone(), x0.clone());
    let o = rk4::Rk4Options { save_every: 7, ..rk4::Rk4Options::new(1e-5) };
    let ow = rk4::Rk4Options { interrupt: Interrupt::from_flag(Arc::new(AtomicBool::new(false))), ..o.clone() };
    let (mut ra, mut rb) = (Recorder::new(16), Recorder::new(16));
    rk4::integrate(&m, 0.0, &mut xa, 0.05, &o, &mut ra).unwrap();
    rk4::integrate(&m, 0.0, &mut xb, 0.05, &ow, &mut rb).unwrap();
    assert_eq!((ra.x, xa), (rb.x, xb));
}

#[test]
fn a_full_recorder_stops_the_run() {
    let (m, x0) = gear();
    let mut rec = Recorder::try_with_capacity(16, 4, 10).unwrap();
    let mut x = x0.clone();
    // natural output: one row per step, far more than 10 over 0.3 s
    let r = dop853::integrate(&m, 0.0, &mut x, 0.3, &Dop853Options::new(&m, 1e-9), &mut rec);
    assert_eq!(r, Err(GearError::OutputLimit { limit: 10 }));
    assert_eq!(rec.len(), 10);
    assert_eq!(rec.is_full(), Some(10));
    let mut rec = Recorder::try_with_capacity(16, 4, 10).unwrap();
    let mut x = x0.clone();
    let r = rk4::integrate(&m, 0.0, &mut x, 0.3, &rk4::Rk4Options { save_every: 1, ..rk4::Rk4Options::new(1e-5) }, &mut rec);
    assert_eq!(r, Err(GearError::OutputLimit { limit: 10 }));
}

#[test]
fn a_huge_allocation_is_an_error_not_an_abort() {
    let r = Recorder::try_with_capacity(16, usize::MAX / 8, u64::MAX);
    assert!(matches!(r, Err(GearError::OutOfMemory { .. })), "{r:?}");
    let r = Recorder::try_with_capacity(16, 1 << 50, u64::MAX); // 2^50 rows of 17 values: 150 PB
    assert!(matches!(r, Err(GearError::OutOfMemory { .. })), "{r:?}");
}

#[test]
fn rk4_rejects_an_infinite_end_time() {
    let (m, x0) = gear();
    let mut x = x0.clone();
    let r = rk4::integrate(&m, 0.0, &mut x, f64::INFINITY, &rk4::Rk4Options { save_every: 1, ..rk4::Rk4Options::new(1e-5) }, &mut NoObserver);
    assert!(matches!(r, Err(GearError::InvalidArgument(_))));
    let r = dop853::integrate(&m, 0.0, &mut x, f64::INFINITY, &Dop853Options::new(&m, 1e-9), &mut NoObserver);
    assert!(matches!(r, Err(GearError::InvalidArgument(_))));
}
