//! The controllers' C functions, called as C calls them: every refused configuration is its
//! status code, every null pointer `DYNREG_NULL_POINTER`, a failed `init` leaves the storage
//! unconfigured (`DYNREG_NOT_INITIALIZED`), a step or reset needs a reference
//! (`DYNREG_NO_REFERENCE`), and the torques, flags and λ̂ of both laws on planar2 and the UR5
//! are the Rust API's bit for bit. The status messages and step flags are checked too.
#![allow(unsafe_code)] // only `assume_init_mut` after `init` wrote the storage, as C relies on

use core::mem::MaybeUninit;
use dynreg::control::reference::{JointSample, JointTrajectory};
use dynreg::{
    Controller, Gains, Manipulator, Matrix, Nam, NamConfig, SampledController, SlotineLi,
    SlotineLiConfig, Status, Vector,
};
use dynreg_capi::planar2::{self, Planar2Nam, Planar2SlotineLi};
use dynreg_capi::status::{self, CODES, FLAGS, dynreg_status_message};
use dynreg_capi::ur5::{self, Ur5Nam, Ur5SlotineLi};
use dynreg_robots::planar2::Planar2;
use dynreg_robots::ur5::Ur5;
use std::ffi::CStr;

const H: f64 = 1e-3;

/// The storage after an `init` that did not return `DYNREG_NULL_POINTER` for it.
fn written<T>(storage: &mut MaybeUninit<T>) -> &mut T {
    // SAFETY: every `init` given a non-null storage writes it before returning.
    unsafe { storage.assume_init_mut() }
}

fn diag<const N: usize>(x: f64) -> [[f64; N]; N] {
    core::array::from_fn(|j| core::array::from_fn(|i| if i == j { x } else { 0.0 }))
}

const P2_NOMINAL: [f64; 2] = <Planar2 as Manipulator<2, 2>>::NOMINAL;

fn nam_init(
    storage: &mut MaybeUninit<Planar2Nam>,
    k1: f64,
    k2: f64,
    kappa: f64,
    l: [f64; 2],
    h: f64,
) -> i32 {
    planar2::planar2_nam_init(
        Some(storage),
        Some(&diag(k1)),
        Some(&diag(k2)),
        kappa,
        Some(&l),
        h,
    )
}

fn sl_init(
    storage: &mut MaybeUninit<Planar2SlotineLi>,
    lambda: f64,
    kd: f64,
    gamma: [f64; 2],
    l: [f64; 2],
    h: f64,
) -> i32 {
    planar2::planar2_slotine_li_init(
        Some(storage),
        Some(&diag(lambda)),
        Some(&diag(kd)),
        Some(&gamma),
        Some(&l),
        h,
    )
}

#[test]
fn refused_configurations_are_their_status_codes() {
    let mut s = MaybeUninit::uninit();
    let nan = f64::NAN;
    let cases = [
        (
            nam_init(&mut s, -100.0, -20.0, 50.0, P2_NOMINAL, 0.0),
            status::PERIOD,
        ),
        (
            nam_init(&mut s, -100.0, -20.0, 50.0, P2_NOMINAL, nan),
            status::PERIOD,
        ),
        (
            nam_init(&mut s, -100.0, -20.0, 50.0, P2_NOMINAL, 10.0),
            status::PERIOD_TOO_LONG,
        ),
        (
            nam_init(&mut s, 100.0, -20.0, 50.0, P2_NOMINAL, H),
            status::GAINS_NOT_HURWITZ,
        ),
        (
            nam_init(&mut s, nan, -20.0, 50.0, P2_NOMINAL, H),
            status::GAIN_NOT_FINITE,
        ),
        (
            nam_init(&mut s, -100.0, -20.0, -1.0, P2_NOMINAL, H),
            status::ADAPTATION_GAIN,
        ),
        (
            nam_init(&mut s, -100.0, -20.0, 50.0, [nan, 1.0], H),
            status::INITIAL_ESTIMATE,
        ),
        (
            nam_init(&mut s, -100.0, -20.0, 50.0, P2_NOMINAL, H),
            status::OK,
        ),
    ];
    for (k, (got, want)) in cases.into_iter().enumerate() {
        assert_eq!(got, want, "Nam case {k}");
    }
    let mut s = MaybeUninit::uninit();
    let cases = [
        (
            sl_init(&mut s, -5.0, 100.0, [1.0; 2], P2_NOMINAL, H),
            status::GAINS,
        ),
        (
            sl_init(&mut s, 5.0, nan, [1.0; 2], P2_NOMINAL, H),
            status::GAINS,
        ),
        (
            sl_init(&mut s, 5.0, 100.0, [0.0, 1.0], P2_NOMINAL, H),
            status::ADAPTATION_GAIN,
        ),
        (
            sl_init(&mut s, 5.0, 100.0, [1.0; 2], [1.0, nan], H),
            status::INITIAL_ESTIMATE,
        ),
        (
            sl_init(&mut s, 5.0, 100.0, [1.0; 2], P2_NOMINAL, -H),
            status::PERIOD,
        ),
        (
            sl_init(&mut s, 5.0, 100.0, [1.0; 2], P2_NOMINAL, H),
            status::OK,
        ),
    ];
    for (k, (got, want)) in cases.into_iter().enumerate() {
        assert_eq!(got, want, "Slotine–Li case {k}");
    }
}

#[test]
fn every_configuration_error_has_its_own_code_and_message() {
    use dynreg::ConfigError as E;
    use dynreg::control::gains::GainError;
    use dynreg::control::robust::ModificationError;
    let codes = [
        status::of_config(E::Period),
        status::of_config(E::PeriodTooLong),
        status::of_config(E::Gains),
        status::of_config(E::AdaptationGain),
        status::of_config(E::Regularization),
        status::of_config(E::InitialEstimate),
        status::of_config(E::Fallback),
        status::of_config(E::PivotRatio),
        status::of_config(E::Estimator),
        status::of_config(E::Modifications(ModificationError::DeadZone)),
        status::of_gains(GainError::NonFinite),
        status::of_gains(GainError::NotHurwitz),
    ];
    let mut sorted = codes.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(
        sorted.len(),
        codes.len(),
        "two errors share a code: {codes:?}"
    );
    assert_eq!(
        status::of_gains(GainError::WrongLength),
        status::GAIN_NOT_FINITE
    );
    // Codes are 0, 1, 2, … in order, each with a distinct non-empty message.
    let mut messages = Vec::new();
    for (k, code) in CODES.iter().enumerate() {
        assert_eq!(code.value, k as i32, "{}", code.name);
        let message = unsafe_free_message(code.value);
        assert_eq!(message, code.message.to_str().expect("ASCII"));
        assert!(!message.is_empty());
        messages.push(message);
    }
    messages.sort_unstable();
    messages.dedup();
    assert_eq!(messages.len(), CODES.len());
    assert_eq!(unsafe_free_message(-1), "unknown status code");
    assert_eq!(
        unsafe_free_message(CODES.len() as i32),
        "unknown status code"
    );
}

/// The message of a code, read back as C would.
fn unsafe_free_message(code: i32) -> String {
    let p = dynreg_status_message(code);
    assert!(!p.is_null());
    // SAFETY: the message is a static NUL-terminated string.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .expect("ASCII")
        .to_string()
}

#[test]
fn every_status_field_is_its_own_flag() {
    assert_eq!(status::flags(&Status::default()), 0);
    let mut seen = 0;
    for (k, flag) in FLAGS.iter().enumerate() {
        assert_eq!(flag.bit, 1 << k, "{}", flag.name);
        let mut s = Status::default();
        match k {
            0 => s.mass_matrix_fallback = true,
            1 => s.reference_not_reached = true,
            2 => s.input_not_finite = true,
            3 => s.torque_replaced = true,
            4 => s.adaptation_projected = true,
            5 => s.torque_saturated = true,
            _ => s.out_of_bounds = true,
        }
        assert_eq!(status::flags(&s), flag.bit, "{}", flag.name);
        seen |= flag.bit;
    }
    assert_eq!(seen, (1 << FLAGS.len()) - 1);
}

#[test]
fn null_pointers_uninitialized_storage_and_missing_references_are_refused() {
    let z = [0.0; 2];
    let (mut tau, mut flags, mut l) = ([f64::NAN; 2], 7u32, [f64::NAN; 2]);
    // init: every pointer.
    let mut s = MaybeUninit::<Planar2Nam>::uninit();
    let (k, g) = (diag(-100.0), diag(-20.0));
    assert_eq!(
        planar2::planar2_nam_init(None, Some(&k), Some(&g), 1.0, Some(&z), H),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_nam_init(Some(&mut s), None, Some(&g), 1.0, Some(&z), H),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_nam_init(Some(&mut s), Some(&k), None, 1.0, Some(&z), H),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_nam_init(Some(&mut s), Some(&k), Some(&g), 1.0, None, H),
        status::NULL_POINTER
    );
    // The last init failed: the storage is valid and unconfigured.
    let nam = written(&mut s);
    assert_eq!(
        planar2::planar2_nam_set_reference(Some(nam), Some(&z), Some(&z), Some(&z)),
        status::NOT_INITIALIZED
    );
    assert_eq!(
        planar2::planar2_nam_reset(Some(nam), 0.0, Some(&z), Some(&z)),
        status::NOT_INITIALIZED
    );
    assert_eq!(
        planar2::planar2_nam_step(
            Some(nam),
            0.0,
            Some(&z),
            Some(&z),
            Some(&mut tau),
            Some(&mut flags)
        ),
        status::NOT_INITIALIZED
    );
    assert_eq!(
        planar2::planar2_nam_lambda_hat(Some(nam), Some(&mut l)),
        status::NOT_INITIALIZED
    );
    assert!(
        tau[0].is_nan() && flags == 7 && l[0].is_nan(),
        "nothing written"
    );

    assert_eq!(
        nam_init(&mut s, -100.0, -20.0, 1.0, P2_NOMINAL, H),
        status::OK
    );
    let nam = written(&mut s);
    // Before any reference.
    assert_eq!(
        planar2::planar2_nam_step(
            Some(nam),
            0.0,
            Some(&z),
            Some(&z),
            Some(&mut tau),
            Some(&mut flags)
        ),
        status::NO_REFERENCE
    );
    assert_eq!(
        planar2::planar2_nam_reset(Some(nam), 0.0, Some(&z), Some(&z)),
        status::NO_REFERENCE
    );
    assert_eq!(
        planar2::planar2_nam_lambda_hat(Some(nam), Some(&mut l)),
        status::OK
    );
    assert_eq!(l, P2_NOMINAL, "lambda_hat before a step is lambda_hat0");
    // Every pointer of every other function.
    assert_eq!(
        planar2::planar2_nam_set_reference(None, Some(&z), Some(&z), Some(&z)),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_nam_set_reference(Some(nam), None, Some(&z), Some(&z)),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_nam_set_reference(Some(nam), Some(&z), None, Some(&z)),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_nam_set_reference(Some(nam), Some(&z), Some(&z), None),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_nam_set_reference(Some(nam), Some(&z), Some(&z), Some(&z)),
        status::OK
    );
    assert_eq!(
        planar2::planar2_nam_reset(None, 0.0, Some(&z), Some(&z)),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_nam_reset(Some(nam), 0.0, None, Some(&z)),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_nam_reset(Some(nam), 0.0, Some(&z), None),
        status::NULL_POINTER
    );
    let (mut tau, mut flags) = ([f64::NAN; 2], 7u32);
    assert_eq!(
        planar2::planar2_nam_step(
            None,
            0.0,
            Some(&z),
            Some(&z),
            Some(&mut tau),
            Some(&mut flags)
        ),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_nam_step(
            Some(nam),
            0.0,
            None,
            Some(&z),
            Some(&mut tau),
            Some(&mut flags)
        ),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_nam_step(
            Some(nam),
            0.0,
            Some(&z),
            None,
            Some(&mut tau),
            Some(&mut flags)
        ),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_nam_step(Some(nam), 0.0, Some(&z), Some(&z), None, Some(&mut flags)),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_nam_step(Some(nam), 0.0, Some(&z), Some(&z), Some(&mut tau), None),
        status::NULL_POINTER
    );
    assert!(tau[0].is_nan() && flags == 7, "nothing written");
    assert_eq!(
        planar2::planar2_nam_lambda_hat(None, Some(&mut l)),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_nam_lambda_hat(Some(nam), None),
        status::NULL_POINTER
    );
    // A non-finite measurement: zero torque, flagged, not an error code.
    let bad = [f64::NAN, 0.0];
    assert_eq!(
        planar2::planar2_nam_step(
            Some(nam),
            0.0,
            Some(&bad),
            Some(&z),
            Some(&mut tau),
            Some(&mut flags)
        ),
        status::OK
    );
    assert_eq!((tau, flags), ([0.0; 2], status::FLAGS[2].bit));

    // The same for Slotine–Li.
    let mut s = MaybeUninit::<Planar2SlotineLi>::uninit();
    let (lam, kd, gamma) = (diag(5.0), diag(100.0), [1.0; 2]);
    assert_eq!(
        planar2::planar2_slotine_li_init(None, Some(&lam), Some(&kd), Some(&gamma), Some(&z), H),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_slotine_li_init(Some(&mut s), None, Some(&kd), Some(&gamma), Some(&z), H),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_slotine_li_init(Some(&mut s), Some(&lam), None, Some(&gamma), Some(&z), H),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_slotine_li_init(Some(&mut s), Some(&lam), Some(&kd), None, Some(&z), H),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_slotine_li_init(
            Some(&mut s),
            Some(&lam),
            Some(&kd),
            Some(&gamma),
            None,
            H
        ),
        status::NULL_POINTER
    );
    let sl = written(&mut s);
    assert_eq!(
        planar2::planar2_slotine_li_set_reference(Some(sl), Some(&z), Some(&z), Some(&z)),
        status::NOT_INITIALIZED
    );
    assert_eq!(
        planar2::planar2_slotine_li_reset(Some(sl), 0.0, Some(&z), Some(&z)),
        status::NOT_INITIALIZED
    );
    assert_eq!(
        planar2::planar2_slotine_li_step(
            Some(sl),
            0.0,
            Some(&z),
            Some(&z),
            Some(&mut tau),
            Some(&mut flags)
        ),
        status::NOT_INITIALIZED
    );
    assert_eq!(
        planar2::planar2_slotine_li_lambda_hat(Some(sl), Some(&mut l)),
        status::NOT_INITIALIZED
    );
    assert_eq!(
        sl_init(&mut s, 5.0, 100.0, gamma, P2_NOMINAL, H),
        status::OK
    );
    let sl = written(&mut s);
    assert_eq!(
        planar2::planar2_slotine_li_step(
            Some(sl),
            0.0,
            Some(&z),
            Some(&z),
            Some(&mut tau),
            Some(&mut flags)
        ),
        status::NO_REFERENCE
    );
    assert_eq!(
        planar2::planar2_slotine_li_reset(Some(sl), 0.0, Some(&z), Some(&z)),
        status::NO_REFERENCE
    );
    assert_eq!(
        planar2::planar2_slotine_li_set_reference(Some(sl), None, Some(&z), Some(&z)),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_slotine_li_reset(Some(sl), 0.0, None, Some(&z)),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_slotine_li_step(Some(sl), 0.0, Some(&z), Some(&z), None, Some(&mut flags)),
        status::NULL_POINTER
    );
    assert_eq!(
        planar2::planar2_slotine_li_lambda_hat(Some(sl), None),
        status::NULL_POINTER
    );
}

/// q_d(t) of joint i: a slow sine per joint.
fn sample<const N: usize>(t: f64) -> JointSample<N> {
    let w = |i: usize| 1.0 + 0.3 * i as f64;
    JointSample {
        q: Vector::from_fn(|i, _| 0.4 * (w(i) * t).sin()),
        qd: Vector::from_fn(|i, _| 0.4 * w(i) * (w(i) * t).cos()),
        qdd: Vector::from_fn(|i, _| -0.4 * w(i) * w(i) * (w(i) * t).sin()),
    }
}

/// Runs `steps` steps of a C controller (through `set_reference` and `step`) and of its Rust
/// twin on the same made-up measurements, restarting both half way; every torque, flag and the
/// λ̂ after every step must be identical.
#[allow(clippy::type_complexity)]
fn compare<const N: usize, const P: usize, S>(
    name: &str,
    storage: &mut S,
    set_reference: extern "C" fn(
        Option<&mut S>,
        Option<&[f64; N]>,
        Option<&[f64; N]>,
        Option<&[f64; N]>,
    ) -> i32,
    reset: extern "C" fn(Option<&mut S>, f64, Option<&[f64; N]>, Option<&[f64; N]>) -> i32,
    step: extern "C" fn(
        Option<&mut S>,
        f64,
        Option<&[f64; N]>,
        Option<&[f64; N]>,
        Option<&mut [f64; N]>,
        Option<&mut u32>,
    ) -> i32,
    lambda_hat: extern "C" fn(Option<&S>, Option<&mut [f64; P]>) -> i32,
    rust: &mut dyn SampledController<N, P>,
) {
    let steps = 400;
    for k in 0..steps {
        let t = k as f64 * H;
        let q: [f64; N] = core::array::from_fn(|i| 0.1 * (3.0 * t + i as f64).cos());
        let qd: [f64; N] = core::array::from_fn(|i| 0.2 * (2.0 * t - i as f64).sin());
        let r = sample::<N>(t);
        let c = |v: &Vector<N>| v.data.0[0];
        assert_eq!(
            set_reference(
                Some(storage),
                Some(&c(&r.q)),
                Some(&c(&r.qd)),
                Some(&c(&r.qdd))
            ),
            status::OK
        );
        if k == steps / 2 {
            assert_eq!(reset(Some(storage), t, Some(&q), Some(&qd)), status::OK);
            rust.reset(t, &Vector::from(q), &Vector::from(qd));
        }
        let (mut tau, mut flags) = ([f64::NAN; N], 0u32);
        assert_eq!(
            step(
                Some(storage),
                t,
                Some(&q),
                Some(&qd),
                Some(&mut tau),
                Some(&mut flags)
            ),
            status::OK
        );
        let out = rust.step(t, &Vector::from(q), &Vector::from(qd));
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&tau),
            bits(out.torque.as_slice()),
            "{name}: torque of step {k}"
        );
        assert_eq!(
            flags,
            status::flags(&out.status),
            "{name}: flags of step {k}"
        );
        let mut l = [f64::NAN; P];
        assert_eq!(lambda_hat(Some(storage), Some(&mut l)), status::OK);
        assert_eq!(
            bits(&l),
            bits(rust.estimate().as_slice()),
            "{name}: lambda_hat after step {k}"
        );
    }
}

fn rust_nam<M: Manipulator<N, P> + Default + 'static, const N: usize, const P: usize>(
    kappa: f64,
) -> Box<dyn SampledController<N, P>> {
    let gains =
        Gains::new(Matrix::identity() * -100.0, Matrix::identity() * -20.0).expect("Hurwitz");
    let law = Nam::new(
        M::default(),
        NamConfig::new(gains, kappa, Vector::from(M::NOMINAL)),
    )
    .expect("valid");
    Box::new(
        Controller::new(law, JointTrajectory(sample::<N>))
            .sampled(H)
            .expect("stable"),
    )
}

fn rust_slotine_li<M: Manipulator<N, P> + Default + 'static, const N: usize, const P: usize>(
    gamma: f64,
) -> Box<dyn SampledController<N, P>> {
    let config = SlotineLiConfig::new(5.0, 50.0, gamma, Vector::from(M::NOMINAL));
    let law = SlotineLi::new(M::default(), config).expect("valid");
    Box::new(
        Controller::new(law, JointTrajectory(sample::<N>))
            .sampled(H)
            .expect("stable"),
    )
}

#[test]
fn planar2_controllers_are_the_rust_api_bit_for_bit() {
    let mut s = MaybeUninit::<Planar2Nam>::uninit();
    assert_eq!(
        nam_init(&mut s, -100.0, -20.0, 50.0, P2_NOMINAL, H),
        status::OK
    );
    compare(
        "planar2 Nam",
        written(&mut s),
        planar2::planar2_nam_set_reference,
        planar2::planar2_nam_reset,
        planar2::planar2_nam_step,
        planar2::planar2_nam_lambda_hat,
        rust_nam::<Planar2, 2, 2>(50.0).as_mut(),
    );
    let mut s = MaybeUninit::<Planar2SlotineLi>::uninit();
    assert_eq!(
        sl_init(&mut s, 5.0, 50.0, [2.0; 2], P2_NOMINAL, H),
        status::OK
    );
    compare(
        "planar2 Slotine–Li",
        written(&mut s),
        planar2::planar2_slotine_li_set_reference,
        planar2::planar2_slotine_li_reset,
        planar2::planar2_slotine_li_step,
        planar2::planar2_slotine_li_lambda_hat,
        rust_slotine_li::<Planar2, 2, 2>(2.0).as_mut(),
    );
}

#[test]
fn ur5_controllers_are_the_rust_api_bit_for_bit() {
    let nominal = <Ur5 as Manipulator<6, 8>>::NOMINAL;
    let mut s = MaybeUninit::<Ur5Nam>::uninit();
    let code = ur5::ur5_nam_init(
        Some(&mut s),
        Some(&diag(-100.0)),
        Some(&diag(-20.0)),
        5.0,
        Some(&nominal),
        H,
    );
    assert_eq!(code, status::OK);
    compare(
        "UR5 Nam",
        written(&mut s),
        ur5::ur5_nam_set_reference,
        ur5::ur5_nam_reset,
        ur5::ur5_nam_step,
        ur5::ur5_nam_lambda_hat,
        rust_nam::<Ur5, 6, 8>(5.0).as_mut(),
    );
    let mut s = MaybeUninit::<Ur5SlotineLi>::uninit();
    let code = ur5::ur5_slotine_li_init(
        Some(&mut s),
        Some(&diag(5.0)),
        Some(&diag(50.0)),
        Some(&[2.0; 8]),
        Some(&nominal),
        H,
    );
    assert_eq!(code, status::OK);
    compare(
        "UR5 Slotine–Li",
        written(&mut s),
        ur5::ur5_slotine_li_set_reference,
        ur5::ur5_slotine_li_reset,
        ur5::ur5_slotine_li_step,
        ur5::ur5_slotine_li_lambda_hat,
        rust_slotine_li::<Ur5, 6, 8>(2.0).as_mut(),
    );
}
