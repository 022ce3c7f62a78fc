//! The BDF's dense output, the roots located on it and the restarts from their far side, and
//! the loop through the stop times that steps, writes the output grid and restarts.

use super::Bdf;
use super::sizes::Dims;
use crate::solve::SolveError;
use crate::solve::grid::{Output, Stops, crosses, record_crossings};
use std::cell::Cell;

/// Steps through the stop times, writes the output grid, locates the roots and restarts at
/// them; returns the number of restarts.
pub(super) fn drive(
    bdf: &mut Bdf<'_, '_, impl Dims>,
    stops: &Stops,
    out: &mut Output<'_>,
    last_t: &Cell<f64>,
) -> Result<usize, SolveError> {
    let system = bdf.system;
    let m = bdf.dims.m();
    let locate = system.use_roots && system.nroots > 0;
    let mut g_old = vec![0.0; system.nroots];
    let mut g_new = vec![0.0; system.nroots];
    let mut g_root = vec![0.0; system.nroots];
    let mut ybuf = vec![0.0; m];
    if locate {
        system.roots(&bdf.diff[..m], bdf.t, &mut g_old);
    }
    let mut restarts = 0;
    let mut stop = 0;
    loop {
        let t_stop = stops.times[stop];
        last_t.set(bdf.t);
        bdf.step(t_stop, stops.max_step)?;
        let t_old = bdf.t - bdf.h;
        if locate {
            system.roots(&bdf.diff[..m], bdf.t, &mut g_new);
            system.root_evals.set(system.root_evals.get() + 1);
            if let Some((t_root, index)) =
                bdf.locate_root(t_old, &g_old, &g_new, &mut ybuf, &mut g_root)
            {
                write_until(bdf, out, t_root)?;
                bdf.interpolate(t_root, &mut ybuf);
                system.roots(&ybuf, t_root, &mut g_new);
                record_crossings(&mut out.events, t_root, index, &g_old, &g_new);
                keep_signs(&mut g_old, &g_new);
                bdf.restart(t_root, &ybuf)?;
                restarts += 1;
                if t_root < t_stop {
                    continue;
                }
            } else {
                keep_signs(&mut g_old, &g_new);
            }
        }
        let t = bdf.t;
        write_until(bdf, out, t)?;
        if t == t_stop {
            if stop + 1 == stops.times.len() {
                return Ok(restarts);
            }
            stop += 1;
            if bdf.options.restart_at_breakpoints {
                ybuf.copy_from_slice(&bdf.diff[..m]);
                bdf.restart(t, &ybuf)?;
                restarts += 1;
            }
        }
    }
}

/// The root functions' values to compare the next step's with: `g`, but where a function is
/// exactly 0, the side it was last seen on, so a crossing through 0 is seen when it arrives on
/// the other side.
fn keep_signs(last: &mut [f64], g: &[f64]) {
    for (last, &g) in last.iter_mut().zip(g) {
        if g != 0.0 {
            *last = g;
        }
    }
}

/// Writes every sample at or before `t_limit` (s) from the last step's polynomial.
fn write_until(
    bdf: &Bdf<'_, '_, impl Dims>,
    out: &mut Output<'_>,
    t_limit: f64,
) -> Result<(), SolveError> {
    while out.col < out.t_eval.len() && out.t_eval[out.col] <= t_limit {
        let t = out.t_eval[out.col];
        if !out.fill(out.col, bdf.system, |row| bdf.interpolate(t, row)) {
            return Err(SolveError::NonFinite { t, what: "state" });
        }
        out.col += 1;
    }
    Ok(())
}

impl<D: Dims> Bdf<'_, '_, D> {
    /// The last step's polynomial at `t` (s), into `out` (m values).
    pub(super) fn interpolate(&self, t: f64, out: &mut [f64]) {
        let m = self.dims.m();
        let (out, y) = (&mut out[..m], &self.diff[..m]);
        out.copy_from_slice(y);
        // Π_{i<j} (t − (t_n − i·h)) / ((i + 1)·h), with t in steps from t_n
        let x = (t - self.t) / self.h;
        let mut p = 1.0;
        for j in 1..=self.order {
            p *= (x + (j - 1) as f64) * self.coefficients.reciprocal[j];
            let row = &self.diff[j * m..(j + 1) * m];
            for s in 0..m {
                out[s] += p * row[s];
            }
        }
    }

    /// The earliest sign change of a root function within the last step, from `t_old` (s),
    /// where they were `g_old`, to `self.t`, where they are `g_new`: its time (the first
    /// located time on the far side) and index.
    fn locate_root(
        &self,
        t_old: f64,
        g_old: &[f64],
        g_new: &[f64],
        ybuf: &mut [f64],
        g: &mut [f64],
    ) -> Option<(f64, usize)> {
        let mut earliest: Option<(f64, usize)> = None;
        for (i, (&a, &b)) in g_old.iter().zip(g_new).enumerate() {
            if !crosses(a, b) {
                continue;
            }
            let root = illinois(t_old, a, self.t, b, |t| {
                self.interpolate(t, ybuf);
                self.system.roots(ybuf, t, g);
                self.system.root_evals.set(self.system.root_evals.get() + 1);
                g[i]
            });
            if earliest.is_none_or(|(t, _)| root < t) {
                earliest = Some((root, i));
            }
        }
        earliest
    }

    /// Starts again from (t, y), with ẏ and the Jacobian evaluated there: at order 2 when the
    /// state is (q, q̇, z) alone, its second derivative (q̈, q⃛, z̈) the far side's, else at
    /// order 1 (the sensitivities' second derivative would need second-order tangents).
    pub(super) fn restart(&mut self, t: f64, y: &[f64]) -> Result<(), SolveError> {
        let (n, m) = (self.dims.n(), self.dims.m());
        let len = 2 * n + self.dims.k();
        self.t = t;
        self.equal_steps = 0;
        self.pending = None;
        self.jacobian_age = usize::MAX;
        self.lu_c = f64::NAN;
        self.diff.fill(0.0);
        self.diff[..m].copy_from_slice(y);
        let mut f = std::mem::take(&mut self.residual);
        let result = self.rhs(t, y, &mut f);
        let h = self.h;
        if result.is_ok() && m == len {
            // ÿ = (q̈, q⃛, z̈) into the scratch row; the differences of the quadratic through
            // y, ẏ and ÿ at spacing h are ∇y = h·ẏ − h²/2·ÿ and ∇²y = h²·ÿ
            let ydd = &mut self.scratch[..m];
            ydd[..n].copy_from_slice(&f[n..2 * n]);
            let dt = 1e-7 * (t.abs() + h);
            self.system
                .acceleration_rate(y, &f, t, dt, &self.zero_params, &mut ydd[n..]);
            for s in 0..m {
                self.diff[m + s] = h * f[s] - 0.5 * h * h * ydd[s];
                self.diff[2 * m + s] = h * h * ydd[s];
            }
            self.order = 2;
        } else {
            for (d, f) in self.diff[m..2 * m].iter_mut().zip(&f) {
                *d = f * h;
            }
            self.order = 1;
        }
        self.residual = f;
        match self.system.take_fault() {
            Some(fault) => Err(fault),
            None => result,
        }
    }
}

/// The root of `g` between `a` (g = `ga`) and `b` (g = `gb`, of the other sign) by the
/// Illinois method, to a few units of roundoff in t: the end of the final bracket on `b`'s
/// side, where g has crossed and is not zero.
fn illinois(
    mut a: f64,
    mut ga: f64,
    mut b: f64,
    mut gb: f64,
    mut g: impl FnMut(f64) -> f64,
) -> f64 {
    let tolerance = 100.0 * f64::EPSILON * (a.abs() + b.abs());
    // which end was kept last time, to halve its value when it is kept twice
    let mut kept = 0i8;
    for _ in 0..100 {
        if (b - a).abs() <= tolerance {
            break;
        }
        let mut t = b - gb * (b - a) / (gb - ga);
        if !(t > a.min(b) && t < a.max(b)) {
            t = 0.5 * (a + b);
        }
        let gt = g(t);
        // a zero counts as not crossed: the restart must be strictly on the far side, where
        // the equations take their new branch
        if gt != 0.0 && (gt > 0.0) == (gb > 0.0) {
            b = t;
            gb = gt;
            if kept == -1 {
                ga *= 0.5;
            }
            kept = -1;
        } else {
            a = t;
            ga = gt;
            if kept == 1 {
                gb *= 0.5;
            }
            kept = 1;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_root_function_at_exactly_zero_is_on_neither_side() {
        assert!(crosses(-1e-17, 2e-17) && crosses(3.0, -1.0));
        assert!(!crosses(-1e-17, 0.0) && !crosses(0.0, 1.0) && !crosses(1.0, 2.0));
        assert!(!crosses(-1.0, f64::NAN));
        // a step ending on 0 keeps the side last seen, so the next step that leaves 0 to the
        // other side is a crossing, and one that returns is not
        let mut last = [-1e-17, 4.0];
        keep_signs(&mut last, &[0.0, 3.0]);
        assert_eq!(last, [-1e-17, 3.0]);
        assert!(crosses(last[0], 2e-17) && !crosses(last[0], -2e-17));
    }

    #[test]
    fn illinois_finds_a_root_to_roundoff() {
        let root = illinois(0.0, -1.0, 2.0, 3.0, |t| t * t - 2.0);
        assert!((root - 2f64.sqrt()).abs() < 1e-14);
        assert!(root * root - 2.0 > 0.0, "the far side");
        // a function that is zero on a whole interval: the root is past it
        let root = illinois(0.0, -1.0, 3.0, 1.0, |t: f64| {
            (t - 2.0).max(0.0) - (1.0 - t).max(0.0)
        });
        assert!(root > 2.0 && root - 2.0 < 1e-13, "{root}");
    }
}
