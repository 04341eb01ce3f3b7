//! The control steps allocate nothing: a counting global allocator wraps the system one, and the
//! number of allocations across many controller evaluations must stay zero. The count is per
//! thread, so tests running in parallel do not see each other's allocations.
#![allow(unsafe_code)] // a GlobalAlloc implementation is unsafe by definition

use dynreg::control::composite::{Composite, CompositeConfig, Estimator};
use dynreg::control::computed_torque::ComputedTorque;
use dynreg::control::gains::Gains;
use dynreg::control::law::{Controller, SampledLaw};
use dynreg::control::nam::{AdaptationForm, DiscreteUpdate, Nam, NamConfig};
use dynreg::control::normalized::{SaneBounds, Update};
use dynreg::control::reference::ExternalInput;
use dynreg::control::robust::{Modifications, Saturation};
use dynreg::control::slotine_li::{SlotineLi, SlotineLiConfig};
use dynreg::control::{ContinuousController, SampledController};
use dynreg::{Manipulator, Vector};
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

/// The paper's K = [[−2, 0, −2, 0], [0, −2, 0, −2]].
fn gains() -> Gains<2> {
    Gains::from_row_major(&[-2.0, 0.0, -2.0, 0.0, 0.0, -2.0, 0.0, -2.0]).unwrap()
}

type Reference = ExternalInput<fn(f64) -> Vector<2>>;

/// The paper's reference form, v(t) = [2 sin t, 4 cos t].
fn reference() -> Reference {
    ExternalInput((|t: f64| Vector::<2>::new(2.0 * t.sin(), 4.0 * t.cos())) as fn(f64) -> Vector<2>)
}

/// Projection onto the physical set, D̂ ⪰ 0.05·I and a saturation that clips: every branch of
/// the modifications.
fn modifications() -> Modifications<2, 2> {
    let mut m = Modifications::physical_for::<Planar2>(0.05, 0.05);
    m.saturation = Some(Saturation {
        limit: Vector::<2>::new(250.0, 120.0),
        hold_adaptation: true,
    });
    m
}

fn config(modified: bool) -> NamConfig<2, 2> {
    let mut cfg = NamConfig::new(gains(), 1000.0, Planar2.nominal());
    if modified {
        cfg.modifications = modifications();
        cfg.gamma = dynreg::control::tuning::nam_metric::<Planar2, 2, 2>(&Planar2.nominal());
    }
    cfg
}

/// Modified: with the robust modifications and sane bounds.
fn slotine_li_config(modified: bool, update: Update<2>) -> SlotineLiConfig<2, 2> {
    let mut cfg = SlotineLiConfig::new(2.0, 20.0, 1.0, Planar2.nominal());
    cfg.reference_gains = Some(gains());
    cfg.update = update;
    if modified {
        cfg.modifications = modifications();
        cfg.sane_bounds = Some(SaneBounds::around(
            &Planar2.nominal(),
            1.0,
            1.0,
            Vector::<2>::repeat(100.0),
        ));
    }
    cfg
}

fn composite_config(
    modified: bool,
    update: Update<2>,
    estimator: Estimator,
) -> CompositeConfig<2, 2> {
    CompositeConfig::new(slotine_li_config(modified, update), estimator)
}

/// Both parameter updates of the gradient laws.
fn updates() -> [Update<2>; 2] {
    [
        Update::Euler,
        Update::Normalized {
            cap: 10.0,
            nominal: Planar2.nominal(),
        },
    ]
}

const ESTIMATORS: [Estimator; 2] = [
    Estimator::Gradient {
        prediction_weight: 1.0,
    },
    Estimator::LeastSquares {
        initial_gain: 1.0,
        forgetting: 0.5,
        max_trace: 10.0,
    },
];

fn sampled<L>(law: L) -> Box<dyn SampledController<2, 2>>
where
    L: SampledLaw<2, 2> + 'static,
{
    Box::new(Controller::new(law, reference()).sampled(1e-3).unwrap())
}

fn continuous<L>(law: L) -> Box<dyn ContinuousController<2, 2>>
where
    L: SampledLaw<2, 2> + 'static,
{
    Box::new(Controller::new(law, reference()))
}

/// Every law, plain and modified, each as `make` builds it (sampled or continuous), in the shape
/// a program choosing the law at run time holds it.
fn every_law<C: ?Sized>(
    make_nam: impl Fn(Nam<Planar2, 2, 2>) -> Box<C>,
    make_slotine_li: impl Fn(SlotineLi<Planar2, 2, 2>) -> Box<C>,
    make_composite: impl Fn(Composite<Planar2, 2, 2>) -> Box<C>,
    make_computed_torque: impl Fn(ComputedTorque<Planar2, 2, 2>) -> Box<C>,
) -> Vec<(String, Box<C>)> {
    let mut laws = Vec::new();
    for modified in [false, true] {
        for update in [DiscreteUpdate::Implicit, DiscreteUpdate::ForwardEuler] {
            for form in [AdaptationForm::Direct, AdaptationForm::Riccati] {
                let mut cfg = config(modified);
                (cfg.update, cfg.form) = (update, form);
                laws.push((
                    format!("Nam {update:?} {form:?}, modified {modified}"),
                    make_nam(Nam::new(Planar2, cfg).unwrap()),
                ));
            }
        }
        for update in updates() {
            let cfg = slotine_li_config(modified, update);
            laws.push((
                format!("Slotine-Li {update:?}, modified {modified}"),
                make_slotine_li(SlotineLi::new(Planar2, cfg).unwrap()),
            ));
            for estimator in ESTIMATORS {
                let cfg = composite_config(modified, update, estimator);
                laws.push((
                    format!("composite {estimator:?} {update:?}, modified {modified}"),
                    make_composite(Composite::new(Planar2, cfg).unwrap()),
                ));
            }
        }
    }
    laws.push((
        "computed torque".into(),
        make_computed_torque(ComputedTorque::new(Planar2, gains(), Planar2.nominal()).unwrap()),
    ));
    laws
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
fn sampled_steps_of_every_law_allocate_nothing() {
    let laws = every_law(sampled, sampled, sampled, sampled);
    assert_eq!(laws.len(), 21);
    for (name, mut law) in laws {
        let (q, qd) = measurement(0);
        law.reset(0.0, &q, &qd);
        let mut checksum = 0.0;
        let count = allocations_during(|| {
            for k in 0..2000 {
                let (q, qd) = measurement(k);
                checksum += law.step(k as f64 * 1e-3, &q, &qd).torque.sum();
                checksum += law.estimate().sum();
            }
        });
        assert_eq!(count, 0, "{name}");
        assert!(checksum.is_finite(), "{name}");
    }
}

#[test]
fn continuous_evaluations_of_every_law_allocate_nothing() {
    let mut state = [0.0; 64];
    let mut derivative = [0.0; 64];
    for (name, mut law) in every_law(continuous, continuous, continuous, continuous) {
        let len = law.state_len();
        let (q, qd) = measurement(0);
        law.initial_state(0.0, &q, &qd, &mut state[..len]);
        let count = allocations_during(|| {
            for k in 0..2000 {
                let (q, qd) = measurement(k);
                let out = law.evaluate(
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
                assert!(out.torque.iter().all(|x| x.is_finite()), "{name}");
            }
        });
        assert_eq!(count, 0, "{name}");
    }
}
