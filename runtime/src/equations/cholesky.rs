//! The dense Cholesky solve of M(q)·q̈ = f that gives a model's accelerations, unrolled for
//! the sizes of the compiled models: the generated per-sample functions, the interpreter and
//! the solver share it.

/// Calls `$f(args, n)` with `n` a literal for the sizes of the compiled models, so that the
/// inlined body is unrolled and free of bounds checks: at n = 4 this takes the factorisation
/// and solve from about 800 instructions to about 230. The arithmetic is the same for every n.
macro_rules! dispatch_size {
    ($f:ident($($arg:expr),*), $n:expr) => {
        match $n {
            1 => $f($($arg,)* 1),
            2 => $f($($arg,)* 2),
            3 => $f($($arg,)* 3),
            4 => $f($($arg,)* 4),
            5 => $f($($arg,)* 5),
            6 => $f($($arg,)* 6),
            n => $f($($arg,)* n),
        }
    };
}

/// In-place Cholesky factorisation of the symmetric positive definite row-major n·n matrix `a`
/// (only its lower triangle is read). On success the strict lower triangle holds L with
/// A = L·Lᵀ and the diagonal the reciprocals 1/L_jj, so that a solve multiplies where it would
/// divide (a division's latency is on the solve's critical path); on a non-positive or
/// non-finite pivot returns its index.
pub fn cholesky_in_place(a: &mut [f64], n: usize) -> Result<(), usize> {
    dispatch_size!(cholesky_in_place_n(a), n)
}

#[inline(always)]
fn cholesky_in_place_n(a: &mut [f64], n: usize) -> Result<(), usize> {
    let a = &mut a[..n * n];
    for j in 0..n {
        let row_j = &mut a[j * n..(j + 1) * n];
        let mut d = row_j[j];
        for &l in &row_j[..j] {
            d -= l * l;
        }
        if !(d > 0.0 && d.is_finite()) {
            return Err(j);
        }
        let inv = 1.0 / d.sqrt();
        row_j[j] = inv;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s * inv;
        }
    }
    Ok(())
}

/// Solves L·Lᵀ·x = b in place, L the factor [`cholesky_in_place`] leaves in the row-major n·n
/// `l` (its diagonal the reciprocals).
pub fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    dispatch_size!(cholesky_solve_n(l, b), n)
}

#[inline(always)]
fn cholesky_solve_n(l: &[f64], b: &mut [f64], n: usize) {
    let (l, b) = (&l[..n * n], &mut b[..n]);
    for i in 0..n {
        let row = &l[i * n..i * n + i];
        let mut s = b[i];
        for (lk, bk) in row.iter().zip(&b[..i]) {
            s -= lk * bk;
        }
        b[i] = s * l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[k * n + i] * b[k];
        }
        b[i] = s * l[i * n + i];
    }
}

/// Solves `M·x = b` in place (`b` becomes x) by factoring `mass` (n·n, row-major, n =
/// `b.len()`) into its Cholesky factor in place, as the solver's accelerations do: the generated
/// per-sample functions call it between the mass matrix and the channels. Returns the index
/// of a non-positive pivot.
pub fn factor_and_solve(mass: &mut [f64], b: &mut [f64]) -> Result<(), usize> {
    let n = b.len();
    cholesky_in_place(mass, n)?;
    cholesky_solve(mass, n, b);
    Ok(())
}
