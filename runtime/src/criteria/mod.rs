//! Whiplash injury criteria evaluated on sampled simulation channels: the functions the
//! entries of the [`catalogue`] are made of.
//!
//! Conventions (docs/outputs.md states them for users):
//!
//! * Vehicle frame: x forward, y up. All kinematic channels passed here are
//!   expressed in the vehicle frame unless stated otherwise.
//! * Channels are sampled at times `t_k` given as a slice in seconds (by
//!   default a uniform grid every 0.1 ms from 0 to 0.3 s, but nothing here
//!   relies on uniform spacing). Every channel slice must have the same length
//!   as the time slice it is used with; mismatched lengths panic.
//! * A channel's maximum/minimum is taken over the samples, with the time of
//!   the FIRST sample that attains it. Inputs are assumed NaN-free.
//! * Time windows such as "t ≤ 150 ms" are evaluated sample by sample as
//!   `t_k <= 0.150 + TIME_TOL` with [`TIME_TOL`] = 1e-9 s, so that grid times
//!   computed as `k as f64 * dt` that land a rounding error above the window
//!   end are still included. The same tolerance is applied to the lower end
//!   `t_k >= 0 - TIME_TOL` and to the contact-end window of NICmax ([`samples_through`]).
//! * Empty inputs yield `NaN` (or `None` where the result is an `Option`),
//!   except [`nkm`], whose class maxima are 0 when no sample occurs.

pub mod catalogue;
pub mod summary;

pub use catalogue::{CATALOGUE, Entry, PEAKS, Run, Values};
pub use summary::{ScenarioSummary, SolverSummary, Summary, scenario_summary, summarize};

/// One g (m/s²), to report accelerations in g: [`whiplash_spec::units::G`].
pub use whiplash_spec::units::G;

/// Tolerance added to window end times (and subtracted from window start
/// times) when selecting samples, s. Absorbs rounding of computed grid times.
pub const TIME_TOL: f64 = 1e-9;

/// End of the NIC window when the head never touches the head restraint, s.
pub const NIC_WINDOW_NO_CONTACT_S: f64 = 0.150;

/// End of the S-shape search window, s.
pub const S_SHAPE_WINDOW_S: f64 = 0.150;

/// End of the ramping search window, s.
pub const RAMPING_WINDOW_S: f64 = 0.100;

/// Nkm intercept for the OC shear force `Fx` (anterior and posterior), N.
pub const NKM_FX_INT_N: f64 = 845.0;

/// Nkm intercept for the OC moment `My` in flexion (`My ≥ 0`), N·m.
pub const NKM_MY_FLEXION_INT_NM: f64 = 88.1;

/// Nkm intercept for the OC moment `My` in extension (`My < 0`), N·m.
pub const NKM_MY_EXTENSION_INT_NM: f64 = 47.5;

/// Maximum and minimum of a sampled channel with the times at which they are
/// first attained.
///
/// `max`/`min` are in the unit of the channel; `t_max`/`t_min` are in s
/// (the unit of the time slice). All fields are `NaN` for an empty channel.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Peak {
    /// Largest sample value, channel unit.
    pub max: f64,
    /// Time of the first sample attaining `max`, s.
    pub t_max: f64,
    /// Smallest sample value, channel unit.
    pub min: f64,
    /// Time of the first sample attaining `min`, s.
    pub t_min: f64,
}

/// Peak (max and min, with first-attainment times) of channel `x` sampled at
/// times `t` (s).
///
/// Ties are resolved in favour of the earliest sample. Returns all-`NaN`
/// for empty input.
///
/// # Panics
///
/// Panics if `t` and `x` differ in length.
pub fn peak(t: &[f64], x: &[f64]) -> Peak {
    assert_same_len("peak", t.len(), x.len());
    // one pass for both, finding what `argmax` and `argmin` find: the first of equal values
    match crate::simulate::Extremes::of(x) {
        Some(e) => Peak {
            max: e.max,
            t_max: t[e.k_max],
            min: e.min,
            t_min: t[e.k_min],
        },
        None => Peak {
            max: f64::NAN,
            t_max: f64::NAN,
            min: f64::NAN,
            t_min: f64::NAN,
        },
    }
}

/// NIC (Boström) at one instant, m²/s²: `0.2·a_rel + v_rel²`.
///
/// `a_rel = ẍ_P1 − ẍ_P4` (m/s²) and `v_rel = ẋ_P1 − ẋ_P4` (m/s) are the
/// horizontal (vehicle-frame x) relative acceleration and velocity of the
/// C7-T1/T1 point P1 with respect to the head CG P4.
pub fn nic(a_rel: f64, v_rel: f64) -> f64 {
    0.2 * a_rel + v_rel * v_rel
}

/// The number of samples of `t` (s, increasing from 0) with `0 ≤ t_k ≤ t_end`, both ends
/// with [`TIME_TOL`]: the window `0..samples_through(t, t_end)` of a criterion that ends at
/// `t_end`.
pub fn samples_through(t: &[f64], t_end: f64) -> usize {
    t.iter().filter(|&&tk| in_window(tk, t_end)).count()
}

/// Nkm (Schmitt) at the occipital condyles: maximum per load class and
/// overall, dimensionless.
///
/// Per sample, `Nkm = |Fx|/845 N + |My|/M_int` with `M_int = 88.1 N·m` in
/// flexion (`My ≥ 0`) and `47.5 N·m` in extension (`My < 0`). The class is
/// given by the signs: flexion/extension from `My`, anterior (`Fx ≥ 0`) /
/// posterior (`Fx < 0`) from `Fx`. A class that never occurs reports 0.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Nkm {
    /// Maximum Nkm over flexion-anterior samples (`My ≥ 0`, `Fx ≥ 0`), dimensionless.
    pub nfa: f64,
    /// Maximum Nkm over extension-anterior samples (`My < 0`, `Fx ≥ 0`), dimensionless.
    pub nea: f64,
    /// Maximum Nkm over flexion-posterior samples (`My ≥ 0`, `Fx < 0`), dimensionless.
    pub nfp: f64,
    /// Maximum Nkm over extension-posterior samples (`My < 0`, `Fx < 0`), dimensionless.
    pub nep: f64,
    /// Maximum over all samples (largest of the four classes), dimensionless.
    pub max: f64,
}

/// Nkm criterion from the OC shear force `shear_oc` (`Fx`, N) and OC moment
/// `moment_oc` (`My`, N·m), sample by sample. See [`Nkm`] for the classes.
///
/// All fields are 0 for empty input.
///
/// # Panics
///
/// Panics if `shear_oc` and `moment_oc` differ in length.
pub fn nkm(shear_oc: &[f64], moment_oc: &[f64]) -> Nkm {
    assert_same_len("nkm", shear_oc.len(), moment_oc.len());
    let mut out = Nkm {
        nfa: 0.0,
        nea: 0.0,
        nfp: 0.0,
        nep: 0.0,
        max: 0.0,
    };
    for (&fx, &my) in shear_oc.iter().zip(moment_oc) {
        let flexion = my >= 0.0;
        let anterior = fx >= 0.0;
        let n = nkm_at(fx, my);
        let slot = match (flexion, anterior) {
            (true, true) => &mut out.nfa,
            (false, true) => &mut out.nea,
            (true, false) => &mut out.nfp,
            (false, false) => &mut out.nep,
        };
        *slot = slot.max(n);
        out.max = out.max.max(n);
    }
    out
}

/// The moment intercept of Nkm for an OC moment `my` (N·m): 88.1 N·m in flexion (`my ≥ 0`),
/// 47.5 N·m in extension.
pub fn nkm_moment_intercept(my: f64) -> f64 {
    if my >= 0.0 {
        NKM_MY_FLEXION_INT_NM
    } else {
        NKM_MY_EXTENSION_INT_NM
    }
}

/// Nkm at one instant, from the OC shear `fx` (N) and moment `my` (N·m), dimensionless:
/// `|Fx|/845 N + |My|/M_int(My)`.
pub fn nkm_at(fx: f64, my: f64) -> f64 {
    fx.abs() / NKM_FX_INT_N + my.abs() / nkm_moment_intercept(my)
}

/// S-shape of the cervical spine (seed paper Fig. 2): upper neck (OC) in
/// flexion while the lower neck is in extension.
///
/// A sample qualifies when `t_k ≤ 150 ms` (with [`TIME_TOL`]),
/// `φ_OC > φ_OC(0)` and `(φ_C7T1 − φ_C7T1(0)) + (φ_C5C6 − φ_C5C6(0)) < 0`,
/// where `(0)` denotes the first sample.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SShape {
    /// Time of the first qualifying sample (start of the first contiguous interval), ms.
    pub start_ms: f64,
    /// Time of the last sample of the first contiguous qualifying interval, ms.
    pub end_ms: f64,
    /// Largest OC flexion `φ_OC − φ_OC(0)` over ALL qualifying samples, deg (> 0).
    pub max_oc_flexion_deg: f64,
    /// Most negative lower-neck sum `(φ_C7T1 − φ_C7T1(0)) + (φ_C5C6 − φ_C5C6(0))`
    /// over ALL qualifying samples, deg (< 0).
    pub min_lower_extension_deg: f64,
}

/// Detects the S-shape from the pivot angles (deg) `phi_c7_t1` (φ_2),
/// `phi_c5_c6` (φ_3) and `phi_oc` (φ_4) sampled at times `t` (s).
///
/// Start/end are the sample times (converted to ms) bounding the FIRST
/// contiguous run of qualifying samples; the extremes are taken over all
/// qualifying samples in the window, including later runs. Returns `None`
/// when no sample qualifies (or the input is empty). See [`SShape`].
///
/// # Panics
///
/// Panics if the four slices differ in length.
pub fn s_shape(t: &[f64], phi_c7_t1: &[f64], phi_c5_c6: &[f64], phi_oc: &[f64]) -> Option<SShape> {
    assert_same_len("s_shape", t.len(), phi_c7_t1.len());
    assert_same_len("s_shape", t.len(), phi_c5_c6.len());
    let lower_neck: Vec<f64> = phi_c7_t1
        .iter()
        .zip(phi_c5_c6)
        .map(|(a, b)| a + b)
        .collect();
    s_shape_of_sum(t, &lower_neck, phi_oc)
}

/// [`s_shape`] from the sum of the lower-neck pivot rotations (deg): every pivot between
/// the thoracic pivot and OC, so a model with more vertebral levels is read the same way.
///
/// # Panics
///
/// Panics if the slices differ in length.
pub fn s_shape_of_sum(t: &[f64], lower_neck: &[f64], phi_oc: &[f64]) -> Option<SShape> {
    assert_same_len("s_shape", t.len(), lower_neck.len());
    assert_same_len("s_shape", t.len(), phi_oc.len());
    if t.is_empty() {
        return None;
    }
    let (lower_0, p4_0) = (lower_neck[0], phi_oc[0]);

    let mut result: Option<SShape> = None;
    // Whether the first contiguous run is still open (previous sample qualified).
    let mut first_run_open = false;
    for k in 0..t.len() {
        let flex = phi_oc[k] - p4_0;
        let lower = lower_neck[k] - lower_0;
        let qualifies = in_window(t[k], S_SHAPE_WINDOW_S) && flex > 0.0 && lower < 0.0;
        if !qualifies {
            first_run_open = false;
            continue;
        }
        let t_ms = t[k] * 1000.0;
        match result.as_mut() {
            None => {
                result = Some(SShape {
                    start_ms: t_ms,
                    end_ms: t_ms,
                    max_oc_flexion_deg: flex,
                    min_lower_extension_deg: lower,
                });
                first_run_open = true;
            }
            Some(s) => {
                if first_run_open {
                    s.end_ms = t_ms;
                }
                s.max_oc_flexion_deg = s.max_oc_flexion_deg.max(flex);
                s.min_lower_extension_deg = s.min_lower_extension_deg.min(lower);
            }
        }
    }
    result
}

/// Ramping (seed paper Fig. 3): rise of the head CG along the T1 y axis at
/// the start of the impact.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Ramping {
    /// Largest rise `y_k − y_0` over the samples with `t_k ≤ 100 ms`, m
    /// (≥ 0; 0.0 when it never rises above the initial value).
    pub max_rise_m: f64,
    /// Time of the first sample attaining `max_rise_m`, ms (the first sample's
    /// time when the rise is 0.0).
    pub t_ms: f64,
}

/// Ramping from `head_cg_in_t1_y` (head CG y coordinate in the T1 frame, m)
/// sampled at times `t` (s): the largest rise above the first sample's value
/// over the samples with `t_k ≤ 100 ms` (with [`TIME_TOL`]) and the time of
/// the first sample attaining it, in ms. The first sample itself counts
/// (rise 0.0), so the rise is never negative. Both fields are `NaN` for
/// empty input.
///
/// # Panics
///
/// Panics if `t` and `head_cg_in_t1_y` differ in length.
pub fn ramping(t: &[f64], head_cg_in_t1_y: &[f64]) -> Ramping {
    assert_same_len("ramping", t.len(), head_cg_in_t1_y.len());
    let y = head_cg_in_t1_y;
    if y.is_empty() {
        return Ramping {
            max_rise_m: f64::NAN,
            t_ms: f64::NAN,
        };
    }
    let y0 = y[0];
    let mut best = (0.0_f64, t[0]);
    for (&tk, &yk) in t.iter().zip(y).skip(1) {
        if !in_window(tk, RAMPING_WINDOW_S) {
            continue;
        }
        let rise = yk - y0;
        if rise > best.0 {
            best = (rise, tk);
        }
    }
    Ramping {
        max_rise_m: best.0,
        t_ms: best.1 * 1000.0,
    }
}

/// One injury-criterion threshold check (the catalogue's limits, [`catalogue::Limit`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Threshold {
    /// Its name (`"NIC"`, `"Nkm"`, `"OC extension moment"`, `"NIC, Euro NCAP medium pulse"`).
    pub name: &'static str,
    /// Threshold value, in `unit`: for a sliding scale, its lower performance limit, where the
    /// points run out.
    pub value: f64,
    /// For a sliding scale, the higher performance limit, below which the criterion scores
    /// full points; absent for a plain threshold.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub higher_performance_limit: Option<f64>,
    /// Unit of `value` and `measured` (`"m^2/s^2"`, `"1"` for dimensionless, `"N*m"`).
    pub unit: &'static str,
    /// Measured value of the criterion, in `unit`.
    pub measured: f64,
    /// `measured > value` (strictly; `false` when `measured` is `NaN`).
    pub exceeded: bool,
}

// ---------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------

fn assert_same_len(what: &str, a: usize, b: usize) {
    assert_eq!(
        a, b,
        "criteria::{what}: channel lengths differ ({a} vs {b})"
    );
}

/// Whether sample time `tk` (s) lies in `[0, t_end]` with [`TIME_TOL`].
pub(crate) fn in_window(tk: f64, t_end: f64) -> bool {
    tk >= -TIME_TOL && tk <= t_end + TIME_TOL
}

/// Index of the first maximum.
pub(crate) fn argmax(x: &[f64]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, &v) in x.iter().enumerate() {
        if best.is_none_or(|b| v > x[b]) {
            best = Some(i);
        }
    }
    best
}

/// Index of the first minimum.
pub(crate) fn argmin(x: &[f64]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, &v) in x.iter().enumerate() {
        if best.is_none_or(|b| v < x[b]) {
            best = Some(i);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = 1e-12;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= EPS * (1.0 + a.abs().max(b.abs()))
    }

    #[track_caller]
    fn assert_close(got: f64, want: f64) {
        assert!(close(got, want), "got {got}, want {want}");
    }

    /// Grid computed as `k * dt`, as a simulator would (so `3 * 0.05` is
    /// 0.15000000000000002 and needs [`TIME_TOL`]).
    fn grid(n: usize, dt: f64) -> Vec<f64> {
        (0..n).map(|k| k as f64 * dt).collect()
    }

    #[test]
    fn grid_rounding_needs_tolerance() {
        // Guards the premise of the tolerance tests below.
        let t3 = grid(4, 0.05)[3];
        assert!(t3 > 0.150, "3 * 0.05 = {t3}");
        assert!(in_window(t3, 0.150));
        assert!(!in_window(0.150 + 1e-6, 0.150));
    }

    #[test]
    fn peak_first_attainment() {
        // (t, x, max, t_max, min, t_min)
        type Case = (&'static [f64], &'static [f64], f64, f64, f64, f64);
        let cases: &[Case] = &[
            // max 3 at samples 1 and 3 -> t=1; min -2 at samples 2 and 4 -> t=2.
            (
                &[0.0, 1.0, 2.0, 3.0, 4.0],
                &[1.0, 3.0, -2.0, 3.0, -2.0],
                3.0,
                1.0,
                -2.0,
                2.0,
            ),
            // constant: both attained first at t0.
            (&[0.5, 0.6, 0.7], &[4.0, 4.0, 4.0], 4.0, 0.5, 4.0, 0.5),
            // single sample.
            (&[0.1], &[-7.0], -7.0, 0.1, -7.0, 0.1),
            // max at last, min at first.
            (&[0.0, 0.1, 0.2], &[-1.0, 0.0, 1.0], 1.0, 0.2, -1.0, 0.0),
        ];
        for &(t, x, max, t_max, min, t_min) in cases {
            let p = peak(t, x);
            assert_eq!(
                p,
                Peak {
                    max,
                    t_max,
                    min,
                    t_min
                },
                "x = {x:?}"
            );
        }
        let p = peak(&[], &[]);
        assert!(p.max.is_nan() && p.t_max.is_nan() && p.min.is_nan() && p.t_min.is_nan());
    }

    #[test]
    #[should_panic(expected = "lengths differ")]
    fn length_mismatch_panics() {
        let _ = peak(&[0.0, 1.0], &[1.0]);
    }

    #[test]
    fn nic_by_hand() {
        // 0.2*a + v^2:  0.2*0 + 0 = 0;  0.2*10 + 1 = 3;  0.2*(-5) + 4 = 3;
        //               0.2*(-50) + 9 = -1;  0.2*2.5 + 0.25 = 0.75
        let a = [0.0, 10.0, -5.0, -50.0, 2.5];
        let v = [0.0, 1.0, -2.0, 3.0, 0.5];
        let want = [0.0, 3.0, 3.0, -1.0, 0.75];
        for ((a, v), w) in a.iter().zip(v).zip(want) {
            assert_close(nic(*a, v), w);
        }
    }

    #[test]
    fn windows_end_with_the_tolerance() {
        // t = k*0.05 s: 0, 0.05, 0.1, 0.15000000000000002, 0.2, 0.25
        let t = grid(6, 0.05);
        let nic = [1.0, 2.0, 3.0, 4.0, 9.0, 12.0];
        let window_max = |end: f64| {
            nic[..samples_through(&t, end)]
                .iter()
                .copied()
                .reduce(f64::max)
        };
        // (end, expected maximum)
        let cases: &[(f64, f64)] = &[
            // 0..150 ms: the sample at 0.15000000000000002 is included by the tolerance -> 4
            // (9 at 0.2 s excluded).
            (NIC_WINDOW_NO_CONTACT_S, 4.0),
            // Ends at 0.12 s: samples 0, 0.05, 0.1 -> 3.
            (0.12, 3.0),
            // Ends exactly on a sample (0.2 s): included -> 9.
            (0.2, 9.0),
            // Ends between samples 0.2 and 0.25 -> 9.
            (0.24, 9.0),
            // The last sample time: the whole run -> 12.
            (t[5], 12.0),
            // Ends before the second sample: only t=0 -> 1.
            (0.01, 1.0),
        ];
        for &(end, want) in cases {
            assert_close(window_max(end).unwrap(), want);
        }
        // No sample in the window.
        assert_eq!(samples_through(&[0.2, 0.3], 0.15), 0);
    }

    #[test]
    fn nkm_classes() {
        // Fx, My -> |Fx|/845 + |My|/M_int
        //  845,    88.1  -> flexion, anterior:  1   + 1   = 2.0  (NFA)
        // -422.5,  44.05 -> flexion, posterior: 0.5 + 0.5 = 1.0  (NFP)
        //  169,   -47.5  -> extension, anterior: 0.2 + 1  = 1.2  (NEA)
        // -845,   -23.75 -> extension, posterior: 1 + 0.5 = 1.5  (NEP)
        //  0,      0     -> flexion, anterior (both >= 0): 0     (NFA)
        //  0,     -9.5   -> extension, anterior: 0 + 0.2 = 0.2   (NEA)
        //  -84.5,  0     -> flexion (My = 0), posterior: 0.1     (NFP)
        let fx = [845.0, -422.5, 169.0, -845.0, 0.0, 0.0, -84.5];
        let my = [88.1, 44.05, -47.5, -23.75, 0.0, -9.5, 0.0];
        let n = nkm(&fx, &my);
        assert_close(n.nfa, 2.0);
        assert_close(n.nfp, 1.0);
        assert_close(n.nea, 1.2);
        assert_close(n.nep, 1.5);
        assert_close(n.max, 2.0);

        // Overall max from an extension class; flexion-posterior and
        // extension-posterior never occur -> 0.
        //  422.5,  17.62 -> NFA: 0.5 + 0.2 = 0.7
        //  0,     -95.0  -> NEA: 0 + 2 = 2.0
        //  84.5,  -4.75  -> NEA: 0.1 + 0.1 = 0.2
        let n = nkm(&[422.5, 0.0, 84.5], &[17.62, -95.0, -4.75]);
        assert_close(n.nfa, 0.7);
        assert_close(n.nea, 2.0);
        assert_eq!(n.nfp, 0.0);
        assert_eq!(n.nep, 0.0);
        assert_close(n.max, 2.0);

        // The same |My| weighs more in extension: 47.5/47.5 = 1 vs 47.5/88.1.
        let ext = nkm(&[0.0], &[-47.5]);
        let flex = nkm(&[0.0], &[47.5]);
        assert_close(ext.max, 1.0);
        assert_close(flex.max, 47.5 / 88.1);

        assert_eq!(
            nkm(&[], &[]),
            Nkm {
                nfa: 0.0,
                nea: 0.0,
                nfp: 0.0,
                nep: 0.0,
                max: 0.0
            }
        );
    }

    #[test]
    fn s_shape_cases() {
        // Offsets φ_2(0) = 2, φ_3(0) = -3, φ_4(0) = 10; values below are
        // written as offset + deviation.
        //  k  t(s)   dφ4  dφ2  dφ3   flex>0  lower<0  qualifies
        //  0  0.00    0    0    0     no             no
        //  1  0.01    1   -1   -1     yes    -2       yes  (start 10 ms)
        //  2  0.02    2   -1    0     yes    -1       yes  (end 20 ms)
        //  3  0.03    3    1    0     yes     1       no
        //  4  0.04    5   -2   -2     yes    -4       yes  (2nd run)
        //  5  0.05   -1   -5   -5     no              no
        //  6  0.15*   6    0   -1     yes    -1       yes  (* = 3*0.05, in by tolerance)
        //  7  0.16   50  -25  -25     yes   -50       no   (after 150 ms)
        // -> start 10, end 20, max flex max(1,2,5,6) = 6, min lower min(-2,-1,-4,-1) = -4.
        let t = [0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 3.0 * 0.05, 0.16];
        let d4 = [0.0, 1.0, 2.0, 3.0, 5.0, -1.0, 6.0, 50.0];
        let d2 = [0.0, -1.0, -1.0, 1.0, -2.0, -5.0, 0.0, -25.0];
        let d3 = [0.0, -1.0, 0.0, 0.0, -2.0, -5.0, -1.0, -25.0];
        let p4: Vec<f64> = d4.iter().map(|d| 10.0 + d).collect();
        let p2: Vec<f64> = d2.iter().map(|d| 2.0 + d).collect();
        let p3: Vec<f64> = d3.iter().map(|d| -3.0 + d).collect();
        let s = s_shape(&t, &p2, &p3, &p4).expect("qualifying samples");
        assert_close(s.start_ms, 10.0);
        assert_close(s.end_ms, 20.0);
        assert_close(s.max_oc_flexion_deg, 6.0);
        assert_close(s.min_lower_extension_deg, -4.0);

        // First run reaches the end of the data: end = last sample time.
        //  k  t     dφ4  lower
        //  1  0.01   1   -1   qualifies
        //  2  0.02   3   -2   qualifies -> start 10, end 20, flex 3, lower -2
        let s = s_shape(
            &[0.0, 0.01, 0.02],
            &[0.0, -1.0, -1.0],
            &[0.0, 0.0, -1.0],
            &[0.0, 1.0, 3.0],
        )
        .expect("qualifying samples");
        assert_eq!((s.start_ms, s.end_ms), (0.01 * 1000.0, 0.02 * 1000.0));
        assert_close(s.max_oc_flexion_deg, 3.0);
        assert_close(s.min_lower_extension_deg, -2.0);

        // Single qualifying sample: start == end.
        let s = s_shape(
            &[0.0, 0.1, 0.2],
            &[0.0, -1.0, 0.0],
            &[0.0, 0.0, 0.0],
            &[0.0, 1.0, 0.0],
        )
        .expect("one qualifying sample");
        assert_close(s.start_ms, 100.0);
        assert_close(s.end_ms, 100.0);

        // None: OC flexes but lower neck never in extension; lower neck in
        // extension but OC never flexes; S-shape only after 150 ms.
        let t = [0.0, 0.05, 0.1, 0.2];
        assert_eq!(
            s_shape(
                &t,
                &[0.0, 1.0, 0.0, 0.0],
                &[0.0, 0.0, 0.0, 0.0],
                &[0.0, 1.0, 2.0, 3.0]
            ),
            None
        );
        assert_eq!(
            s_shape(
                &t,
                &[0.0, -1.0, -2.0, -3.0],
                &[0.0; 4],
                &[0.0, 0.0, -1.0, -2.0]
            ),
            None
        );
        assert_eq!(
            s_shape(&t, &[0.0, 0.0, 0.0, -3.0], &[0.0; 4], &[0.0, 0.0, 0.0, 2.0]),
            None
        );
        assert_eq!(s_shape(&[], &[], &[], &[]), None);
    }

    #[test]
    fn ramping_cases() {
        // t = k*0.025: 0, 25, 50, 75, 100 (4*0.025), 125, 150 ms
        // y - y0 = 0, -0.01, 0.01, 0.03, 0.03, 0.10 (after 100 ms), 0.05
        // -> max rise 0.03 first at 75 ms (tie at 100 ms).
        let t = grid(7, 0.025);
        let y = [0.30, 0.29, 0.31, 0.33, 0.33, 0.40, 0.35];
        let r = ramping(&t, &y);
        assert_close(r.max_rise_m, 0.33 - 0.30);
        assert_close(r.t_ms, 75.0);

        // Rise peaking exactly at the window end (100 ms) is included.
        let r = ramping(&t, &[0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06]);
        assert_close(r.max_rise_m, 0.04);
        assert_close(r.t_ms, 100.0);

        // Never rises: 0.0 at the first sample's time.
        let r = ramping(&[0.002, 0.01, 0.05], &[0.3, 0.29, 0.25]);
        assert_eq!(
            r,
            Ramping {
                max_rise_m: 0.0,
                t_ms: 2.0
            }
        );
        // Constant: no rise above the initial value -> 0.0 at the first sample.
        let r = ramping(&t, &[0.1; 7]);
        assert_eq!(
            r,
            Ramping {
                max_rise_m: 0.0,
                t_ms: 0.0
            }
        );

        let r = ramping(&[], &[]);
        assert!(r.max_rise_m.is_nan() && r.t_ms.is_nan());
    }

    #[test]
    fn results_are_serializable() {
        fn is_serialize<T: serde::Serialize>() {}
        is_serialize::<Peak>();
        is_serialize::<Nkm>();
        is_serialize::<SShape>();
        is_serialize::<Ramping>();
        is_serialize::<Threshold>();
    }
}
