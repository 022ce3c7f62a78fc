//! The sizes a BDF solve runs at: known at compile time for every compiled model's number of
//! coordinates, alone and with one sensitivity ([`Fixed`]), at run time for any other
//! ([`Dynamic`]), chosen by [`at_sizes`] from the list whiplash-codegen writes.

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
        /// Runs `work` at the sizes (n, m): known to the compiler ([`Fixed`], the loops over
        /// the states unroll) when n is a compiled model's number of coordinates and m is
        /// 2n (the state alone) or 4n (with one sensitivity), known at run time only
        /// ([`Dynamic`]) else.
        pub(super) fn at_sizes<W: AtSizes>(n: usize, m: usize, work: W) -> W::Output {
            match (n, m) {
                $(
                    ($n, m) if m == 2 * $n => work.at(Fixed::<$n, { 2 * $n }>),
                    ($n, m) if m == 4 * $n => work.at(Fixed::<$n, { 4 * $n }>),
                )*
                _ => work.at(Dynamic { n, m }),
            }
        }
    };
}

compiled_coordinates!(define_at_sizes);

/// The sizes of a solve: n coordinates and m = 2n·(1 + sensitivities) states.
pub(super) trait Dims: Copy {
    /// Whether the sizes are known at compile time (for the test that every compiled model's
    /// are).
    #[cfg(test)]
    const FIXED: bool;
    fn n(self) -> usize;
    fn m(self) -> usize;
}

/// Sizes known at compile time.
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
    fn m(self) -> usize {
        M
    }
}

/// Sizes known at run time.
#[derive(Clone, Copy)]
pub(super) struct Dynamic {
    pub(super) n: usize,
    pub(super) m: usize,
}

impl Dims for Dynamic {
    #[cfg(test)]
    const FIXED: bool = false;
    fn n(self) -> usize {
        self.n
    }
    fn m(self) -> usize {
        self.m
    }
}
