//! The C ABI of dynreg: a static library (`libdynreg_capi.a`) and its headers in `capi/include/`.
//!
//! | C names | what | where |
//! |---|---|---|
//! | `NAME_FUNCTION` (`planar2_mass_matrix`, …) | every generated model function | generated into `dynreg_robots::NAME::c_abi`, declared by `NAME.h` (generated too) |
//! | `NAME_nam_*`, `NAME_slotine_li_*` | the sampled laws on caller-provided storage | [`c_controllers!`] per model here, declared by `NAME_control.h` ([`header::control`]) |
//! | `DYNREG_*`, `dynreg_status_message` | status codes, step flags | [`status`], declared by `dynreg.h` ([`header::common`]) |
//!
//! Every pointer arrives as `Option<&T>` / `Option<&mut T>` of a fixed-size array or of the
//! storage type, which Rust guarantees has the ABI of a nullable C pointer: null is checked
//! (`DYNREG_NULL_POINTER`, nothing written) without `unsafe`, and the only unsafe token in the C
//! layer is `#[unsafe(no_mangle)]`. Alignment, array lengths and calling `init` before the other
//! functions of a controller are the caller's preconditions (docs/c-api.md).
//!
//! No C function can panic: arrays have their length in their type, every index is a constant
//! or a destructuring, and the laws and generated functions they call neither panic nor
//! allocate (`tests/tests/allocation.rs` counts). Were one ever to panic, an `extern "C"`
//! function aborts rather than unwinding into C.
//!
//! The layer depends on the runtime and the generated models; neither knows about it.

pub mod controllers;
pub mod header;
pub mod status;

/// The two-link arm: its model's C ABI and its controllers.
pub mod planar2 {
    use dynreg_robots::planar2::Planar2;
    pub use dynreg_robots::planar2::c_abi as model;

    crate::c_controllers!(Planar2, 2, 2,
        nam: Planar2Nam {
            planar2_nam_init, planar2_nam_set_reference, planar2_nam_reset, planar2_nam_step,
            planar2_nam_lambda_hat,
        },
        slotine_li: Planar2SlotineLi {
            planar2_slotine_li_init, planar2_slotine_li_set_reference, planar2_slotine_li_reset,
            planar2_slotine_li_step, planar2_slotine_li_lambda_hat,
        },
    );
}

/// The UR5 with its uncertain payload: its model's C ABI and its controllers.
pub mod ur5 {
    use dynreg_robots::ur5::Ur5;
    pub use dynreg_robots::ur5::c_abi as model;

    crate::c_controllers!(Ur5, 6, 8,
        nam: Ur5Nam {
            ur5_nam_init, ur5_nam_set_reference, ur5_nam_reset, ur5_nam_step, ur5_nam_lambda_hat,
        },
        slotine_li: Ur5SlotineLi {
            ur5_slotine_li_init, ur5_slotine_li_set_reference, ur5_slotine_li_reset,
            ur5_slotine_li_step, ur5_slotine_li_lambda_hat,
        },
    );
}

/// The models with C controllers, as their `NAME_control.h` describes them.
pub const MODELS: [header::Model; 2] = [
    header::Model {
        name: "planar2",
        nam: header::Layout::of::<planar2::Planar2Nam>(),
        slotine_li: header::Layout::of::<planar2::Planar2SlotineLi>(),
    },
    header::Model {
        name: "ur5",
        nam: header::Layout::of::<ur5::Ur5Nam>(),
        slotine_li: header::Layout::of::<ur5::Ur5SlotineLi>(),
    },
];
