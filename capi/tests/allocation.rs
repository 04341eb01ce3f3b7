//! The C functions allocate nothing: init, set_reference, reset, step and lambda_hat of both laws
//! on planar2 and the UR5, and the model functions a loop calls, under a counting global
//! allocator (per thread, so parallel tests do not see each other's allocations).
#![allow(unsafe_code)] // a GlobalAlloc implementation is unsafe by definition

use core::mem::MaybeUninit;
use dynreg::Manipulator;
use dynreg_capi::{planar2, status, ur5};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Const-initialized: reading it never allocates.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn diag<const N: usize>(x: f64) -> [[f64; N]; N] {
    core::array::from_fn(|j| core::array::from_fn(|i| if i == j { x } else { 0.0 }))
}

/// Allocations made while `f` runs.
fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

/// `init` and 200 steps of one law, the storage on the stack as C would hold it.
macro_rules! loop_allocations {
    ($n:literal, $p:literal, $storage:ty, $init:expr, $set:path, $reset:path, $step:path,
     $lambda_hat:path) => {{
        let mut storage = MaybeUninit::<$storage>::uninit();
        allocations_during(|| {
            #[allow(clippy::redundant_closure_call)]
            let code = ($init)(&mut storage);
            assert_eq!(code, status::OK);
            // SAFETY: init wrote the storage.
            let s = unsafe { storage.assume_init_mut() };
            let (mut tau, mut flags, mut l) = ([0.0; $n], 0u32, [0.0; $p]);
            for k in 0..200 {
                let t = k as f64 * 1e-3;
                let q: [f64; $n] = core::array::from_fn(|i| 0.3 * (t + i as f64).sin());
                let qd: [f64; $n] = core::array::from_fn(|i| 0.3 * (t + i as f64).cos());
                assert_eq!(
                    $set(Some(&mut *s), Some(&q), Some(&qd), Some(&q)),
                    status::OK
                );
                if k == 100 {
                    assert_eq!($reset(Some(&mut *s), t, Some(&q), Some(&qd)), status::OK);
                }
                let code = $step(
                    Some(&mut *s),
                    t,
                    Some(&q),
                    Some(&qd),
                    Some(&mut tau),
                    Some(&mut flags),
                );
                assert_eq!(code, status::OK);
                assert_eq!($lambda_hat(Some(&*s), Some(&mut l)), status::OK);
            }
        })
    }};
}

#[test]
fn the_controllers_allocate_nothing() {
    let p2 = <dynreg_robots::planar2::Planar2 as Manipulator<2, 2>>::NOMINAL;
    let u5 = <dynreg_robots::ur5::Ur5 as Manipulator<6, 8>>::NOMINAL;
    let counts = [
        loop_allocations!(
            2,
            2,
            planar2::Planar2Nam,
            |s| planar2::planar2_nam_init(
                Some(s),
                Some(&diag(-100.0)),
                Some(&diag(-20.0)),
                50.0,
                Some(&p2),
                1e-3
            ),
            planar2::planar2_nam_set_reference,
            planar2::planar2_nam_reset,
            planar2::planar2_nam_step,
            planar2::planar2_nam_lambda_hat
        ),
        loop_allocations!(
            2,
            2,
            planar2::Planar2SlotineLi,
            |s| planar2::planar2_slotine_li_init(
                Some(s),
                Some(&diag(5.0)),
                Some(&diag(50.0)),
                Some(&[1.0; 2]),
                Some(&p2),
                1e-3
            ),
            planar2::planar2_slotine_li_set_reference,
            planar2::planar2_slotine_li_reset,
            planar2::planar2_slotine_li_step,
            planar2::planar2_slotine_li_lambda_hat
        ),
        loop_allocations!(
            6,
            8,
            ur5::Ur5Nam,
            |s| ur5::ur5_nam_init(
                Some(s),
                Some(&diag(-100.0)),
                Some(&diag(-20.0)),
                5.0,
                Some(&u5),
                1e-3
            ),
            ur5::ur5_nam_set_reference,
            ur5::ur5_nam_reset,
            ur5::ur5_nam_step,
            ur5::ur5_nam_lambda_hat
        ),
        loop_allocations!(
            6,
            8,
            ur5::Ur5SlotineLi,
            |s| ur5::ur5_slotine_li_init(
                Some(s),
                Some(&diag(5.0)),
                Some(&diag(50.0)),
                Some(&[1.0; 8]),
                Some(&u5),
                1e-3
            ),
            ur5::ur5_slotine_li_set_reference,
            ur5::ur5_slotine_li_reset,
            ur5::ur5_slotine_li_step,
            ur5::ur5_slotine_li_lambda_hat
        ),
    ];
    assert_eq!(
        counts, [0; 4],
        "allocations of Nam, Slotine–Li on planar2, UR5"
    );
}

#[test]
fn the_model_functions_allocate_nothing() {
    use planar2::model::*;
    let lambda = <dynreg_robots::planar2::Planar2 as Manipulator<2, 2>>::NOMINAL;
    let n = allocations_during(|| {
        let (q, qd) = ([0.3, -0.2], [0.1, 0.4]);
        let (mut v, mut m, mut y, mut pose) =
            ([0.0; 2], [[0.0; 2]; 2], [[0.0; 2]; 2], [[0.0; 4]; 4]);
        assert_eq!(
            planar2_mass_matrix(Some(&q), Some(&lambda), Some(&mut m)),
            status::OK
        );
        assert_eq!(
            planar2_coriolis_and_friction(Some(&q), Some(&qd), Some(&lambda), Some(&mut v)),
            status::OK
        );
        assert_eq!(
            planar2_gravity(Some(&q), Some(&lambda), Some(&mut v)),
            status::OK
        );
        assert_eq!(
            planar2_regressor(Some(&q), Some(&qd), Some(&qd), Some(&mut y)),
            status::OK
        );
        assert_eq!(planar2_tip_pose(Some(&q), Some(&mut pose)), status::OK);
    });
    assert_eq!(n, 0);
}
