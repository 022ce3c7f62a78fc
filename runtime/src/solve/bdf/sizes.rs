//! The sizes a BDF solve runs at: known at compile time for every compiled model's number of
//! coordinates without first-order states, alone and with one sensitivity ([`Fixed`]), at
//! run time for any other and for every model with first-order states ([`Dynamic`]), chosen
//! by [`at_sizes`] from the list whiplash-codegen writes.

/// A computation generic in the sizes of a solve, run at the sizes [`at_sizes`] chooses.
pub(super) trait AtSizes {
    type Output;
    fn at<D: Dims>(self, dims: D) -> Self::Output;
}

// `compiled_coordinates!`, the numbers of coordinates of every compiled model, written by
// whiplash-codegen's `compile_with` (extra models such as the benchmarks' chains included)
include!(concat!(env!("OUT_DIR"), "/sizes.rs"));

/// Defines [`at_sizes`] for the numbers of coordinates listed.
macro_rules! define_at_sizes {
    ($($n:literal),*) => {
        /// Runs `work` at the sizes (n, k, m): known to the compiler ([`Fixed`], the loops
        /// over the states unroll) when there are no first-order states (k = 0), n is a
        /// compiled model's number of coordinates and m is 2n (the state alone) or 4n (with
        /// one sensitivity), known at run time only ([`Dynamic`]) else.
        pub(super) fn at_sizes<W: AtSizes>(n: usize, k: usize, m: usize, work: W) -> W::Output {
            if k > 0 {
                return work.at(Dynamic { n, k, m });
            }
            match (n, m) {
                $(
                    ($n, m) if m == 2 * $n => work.at(Fixed::<$n, { 2 * $n }>),
                    ($n, m) if m == 4 * $n => work.at(Fixed::<$n, { 4 * $n }>),
                )*
                _ => work.at(Dynamic { n, k, m }),
            }
        }
    };
}

compiled_coordinates!(define_at_sizes);

/// The sizes of a solve: n coordinates, k first-order states and m = (2n + k)·(1 +
/// sensitivities) states.
pub(super) trait Dims: Copy {
    /// Whether the sizes are known at compile time (for the test that every compiled model's
    /// are).
    #[cfg(test)]
    const FIXED: bool;
    fn n(self) -> usize;
    fn k(self) -> usize;
    fn m(self) -> usize;
}

/// Sizes known at compile time, of a model without first-order states.
#[derive(Clone, Copy)]
pub(super) struct Fixed<const N: usize, const M: usize>;

impl<const N: usize, const M: usize> Dims for Fixed<N, M> {
    #[cfg(test)]
    const FIXED: bool = true;
    #[inline(always)]
    fn n(self) -> usize {
        N
    }
    #[inline(always)]
    fn k(self) -> usize {
        0
    }
    #[inline(always)]
    fn m(self) -> usize {
        M
    }
}

/// Sizes known at run time.
#[derive(Clone, Copy)]
pub(super) struct Dynamic {
    pub(super) n: usize,
    pub(super) k: usize,
    pub(super) m: usize,
}

impl Dims for Dynamic {
    #[cfg(test)]
    const FIXED: bool = false;
    fn n(self) -> usize {
        self.n
    }
    fn k(self) -> usize {
        self.k
    }
    fn m(self) -> usize {
        self.m
    }
}
