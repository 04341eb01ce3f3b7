//! The control steps allocate nothing: a counting global allocator wraps the system one, and the
//! number of allocations across many controller evaluations must stay zero. The count is per
//! thread, so tests running in parallel do not see each other's allocations.
#![allow(unsafe_code)] // a GlobalAlloc implementation is unsafe by definition

use dynreg::control::computed_torque::ComputedTorque;
use dynreg::control::nam::{AdaptationForm, DiscreteUpdate, Nam, NamConfig};
use dynreg::control::robust::Modifications;
use dynreg::control::{ContinuousController, SampledController};
use dynreg::{Manipulator, Vector};
use dynreg_examples::scenario;
use dynreg_robots::planar2::Planar2;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Const-initialized: reading it never allocates.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count_one() {
    ALLOCATIONS.with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count_one();
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count_one();
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations made while `f` runs.
fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

/// A measurement moving along a circle, so every branch of the law sees fresh values.
fn measurement(k: usize) -> (Vector<2>, Vector<2>) {
    let t = k as f64 * 1e-3;
    (
        Vector::<2>::new(0.8 + 0.3 * t.sin(), 1.0 + 0.2 * t.cos()),
        Vector::<2>::new(0.3 * t.cos(), -0.2 * t.sin()),
    )
}

fn config(modified: bool) -> NamConfig<2, 2> {
    let mut cfg = NamConfig::new(scenario::paper_gains(), 1000.0, scenario::paper_initial());
    if modified {
        let mut m = Modifications::physical_for::<Planar2>(0.05);
        m.saturation = Some(dynreg::control::robust::Saturation {
            limit: Vector::<2>::new(250.0, 120.0),
            hold_adaptation: true,
        });
        cfg.modifications = Some(m);
    }
    cfg
}

#[test]
fn the_counter_sees_allocations() {
    let count = allocations_during(|| {
        let v = std::hint::black_box(vec![1.0_f64; 16]);
        assert_eq!(v.len(), 16);
    });
    assert!(count >= 1);
}

#[test]
fn sampled_nam_steps_allocate_nothing() {
    for (update, modified) in [
        (DiscreteUpdate::Implicit, false),
        (DiscreteUpdate::ForwardEuler, false),
        (DiscreteUpdate::Implicit, true),
    ] {
        let nam = Nam::new(Planar2, scenario::paper_reference(), config(modified)).unwrap();
        let mut sampled = nam.sampled(1e-3, update).unwrap();
        let (q, qd) = measurement(0);
        sampled.reset(0.0, &q, &qd);
        let mut checksum = 0.0;
        let count = allocations_during(|| {
            for k in 0..2000 {
                let (q, qd) = measurement(k);
                checksum += sampled.step(k as f64 * 1e-3, &q, &qd).torque.sum();
            }
        });
        assert_eq!(count, 0, "{update:?}, modified {modified}");
        assert!(checksum.is_finite());
    }
}

#[test]
fn continuous_nam_and_computed_torque_evaluations_allocate_nothing() {
    let mut state = [0.0; 64];
    let mut derivative = [0.0; 64];
    for (form, modified) in [
        (AdaptationForm::Direct, false),
        (AdaptationForm::Riccati, false),
        (AdaptationForm::Direct, true),
    ] {
        let mut cfg = config(modified);
        cfg.form = form;
        let mut nam = Nam::new(Planar2, scenario::paper_reference(), cfg).unwrap();
        let len = nam.state_len();
        let (q, qd) = measurement(0);
        nam.initial_state(0.0, &q, &qd, &mut state[..len]);
        let count = allocations_during(|| {
            for k in 0..2000 {
                let (q, qd) = measurement(k);
                let out = nam.evaluate(
                    k as f64 * 1e-3,
                    &q,
                    &qd,
                    &state[..len],
                    &mut derivative[..len],
                );
                // A crude Euler step keeps the state moving.
                for (s, d) in state[..len].iter_mut().zip(&derivative[..len]) {
                    *s += 1e-4 * d;
                }
                assert!(out.torque.iter().all(|x| x.is_finite()));
            }
        });
        assert_eq!(count, 0, "{form:?}, modified {modified}");
    }
    let mut ct = ComputedTorque::new(
        Planar2,
        scenario::paper_reference(),
        scenario::paper_gains(),
        Planar2.nominal(),
    )
    .sampled(1e-3)
    .unwrap();
    let count = allocations_during(|| {
        for k in 0..2000 {
            let (q, qd) = measurement(k);
            let _ = ct.step(k as f64 * 1e-3, &q, &qd);
        }
    });
    assert_eq!(count, 0, "computed torque");
}
